find_package(benchmark REQUIRED)
add_executable(bench_kernels bench_kernels.cpp bench_dimension.cpp)
target_link_libraries(bench_kernels PRIVATE kinoatlas kinoatlas_build_info benchmark::benchmark)
target_compile_definitions(bench_kernels PRIVATE KINOATLAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
