cmake_minimum_required(VERSION 3.25)
project(kinoatlas VERSION 0.3.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(KINOATLAS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KINOATLAS_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(KINOATLAS_REQUIRE_PYTHON_TESTS "Fail to configure when the Python tests cannot run (the Makefile sets it)" OFF)
option(KINOATLAS_SANITIZE "Build everything with AddressSanitizer and UBSan" OFF)
option(KINOATLAS_TSAN "Build everything with ThreadSanitizer (the threaded code's tests: make test-threads)" OFF)
option(KINOATLAS_FUZZ "Build libFuzzer targets of the input readers (clang only)" OFF)
set(KINOATLAS_FUZZ_CASES 400 CACHE STRING "Cases of the mutation fuzzer test (input_fuzz)")
set(KINOATLAS_FUZZ_BOUND 30 CACHE STRING "Seconds one case of input_fuzz may take (a hang past it fails)")

# Required: the numerics, the file formats, the command line.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
find_package(fcl 0.7 REQUIRED)  # collision geometry (Debian: libfcl-dev)
find_package(Qhull REQUIRED)  # the atlas's redundant half-planes (Debian: libqhull-dev)
find_package(SQLite3 REQUIRED)  # benchmark databases in OMPL's schema (Debian: libsqlite3-dev)
# nanoflann is header-only and Debian ships no CMake config for it.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

# Optional: OMPL's planners side by side with ours, MuJoCo as an independent
# simulated robot. Each is on by default when found; a build without them
# still plans, checks and renders (the CLI says which is not built in).
find_package(ompl QUIET)
find_package(mujoco QUIET)  # its CMake config needs Qhull and OpenGL's development files
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(ipopt QUIET IMPORTED_TARGET ipopt)  # Debian: coinor-libipopt-dev (MUMPS inside)
endif()
option(KINOATLAS_WITH_OMPL "OMPL's control planners (plan --planner ompl-*)" ${ompl_FOUND})
option(KINOATLAS_WITH_MUJOCO "MuJoCo as a simulated robot (track --engine mujoco)" ${mujoco_FOUND})
option(KINOATLAS_WITH_IPOPT "Ipopt, the optimizer of kinoatlas optimize" ${ipopt_FOUND})
if(KINOATLAS_WITH_IPOPT AND NOT ipopt_FOUND)
  message(FATAL_ERROR "KINOATLAS_WITH_IPOPT is ON but Ipopt was not found (Debian: coinor-libipopt-dev)")
endif()
if(KINOATLAS_WITH_OMPL AND NOT ompl_FOUND)
  message(FATAL_ERROR "KINOATLAS_WITH_OMPL is ON but OMPL was not found (Debian: libompl-dev)")
endif()
if(KINOATLAS_WITH_MUJOCO AND NOT mujoco_FOUND)
  message(FATAL_ERROR "KINOATLAS_WITH_MUJOCO is ON but MuJoCo was not found (Debian: libmujoco-dev)")
endif()
# Optional: the Python module (pybind11, NumPy for its tests). Build it
# against Debian's interpreter: -DPython3_EXECUTABLE=/usr/bin/python3 (the
# Makefile does), not a pyenv shim without Debian's modules. Not with the
# sanitizers (the interpreter would need their runtime preloaded).
if(NOT KINOATLAS_SANITIZE AND NOT KINOATLAS_TSAN)
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 CONFIG QUIET)
endif()
if(pybind11_FOUND AND Python3_Development.Module_FOUND)
  set(kinoatlas_python_found ON)
else()
  set(kinoatlas_python_found OFF)
endif()
option(KINOATLAS_WITH_PYTHON "The kinoatlas Python module (pybind11)" ${kinoatlas_python_found})
if(KINOATLAS_WITH_PYTHON AND NOT kinoatlas_python_found)
  message(FATAL_ERROR "KINOATLAS_WITH_PYTHON is ON but pybind11 or Python's headers were not found "
                      "(Debian: pybind11-dev python3-dev)")
endif()
message(STATUS "kinoatlas: OMPL ${KINOATLAS_WITH_OMPL}, MuJoCo ${KINOATLAS_WITH_MUJOCO}, Ipopt ${KINOATLAS_WITH_IPOPT}, "
               "Python ${KINOATLAS_WITH_PYTHON}")

add_compile_options(-Wall -Wextra)
if(KINOATLAS_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(KINOATLAS_TSAN)
  if(KINOATLAS_SANITIZE)
    message(FATAL_ERROR "KINOATLAS_TSAN and KINOATLAS_SANITIZE exclude each other (one sanitizer runtime per build)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(KINOATLAS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "KINOATLAS_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for the fuzzers' guidance
endif()

# The page's template and scripts are embedded into the library, so that a
# rendered page needs nothing but itself; the 3-D page inlines Debian's
# three.js (libjs-three) and its orbit controls.
find_path(KINOATLAS_THREE_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
if(NOT KINOATLAS_THREE_DIR OR NOT EXISTS ${KINOATLAS_THREE_DIR}/examples/js/controls/OrbitControls.js)
  message(FATAL_ERROR "three.js not found: install Debian's libjs-three (make deps does)")
endif()
include(cmake/EmbedText.cmake)
kinoatlas_embed_text(${CMAKE_CURRENT_BINARY_DIR}/generated/page_assets.cpp
    kPageTemplate src/view/page/page.html
    kPagePlayer src/view/page/page_player.js
    kPagePlane src/view/page/page_plane.js
    kPageSpace src/view/page/page_space.js
    kThreeScript ${KINOATLAS_THREE_DIR}/three.min.js
    kOrbitControls ${KINOATLAS_THREE_DIR}/examples/js/controls/OrbitControls.js)

# The library, stage by stage (docs/DESIGN.md: each group uses only those above it).
set(KINOATLAS_CORE src/core/box_quadratic.cpp src/core/error.cpp src/core/output_file.cpp src/core/nearest_index.cpp src/core/point_index.cpp
    src/core/fork_join.cpp src/core/termination.cpp src/core/yaml_fields.cpp src/core/input_text.cpp
    src/core/version.cpp)
set(KINOATLAS_MODEL src/model/model_io.cpp src/model/kinematics.cpp src/model/closure.cpp
    src/model/spatial_kinematics.cpp src/model/closure_rows.cpp src/model/task_space_state.cpp
    src/model/dynamics.cpp src/model/constraint_projection.cpp src/model/state_input.cpp
    src/model/reachable_region.cpp src/model/shape.cpp src/model/shape_io.cpp src/model/mjcf_import.cpp)
set(KINOATLAS_COLLISION src/collision/work_cell.cpp src/collision/collision_checker.cpp)
set(KINOATLAS_MANIFOLD src/manifold/manifold.cpp src/manifold/metric.cpp src/manifold/chart.cpp
    src/manifold/atlas.cpp src/manifold/redundant_half_planes.cpp src/manifold/integrator.cpp src/manifold/projected_rk4.cpp)
set(KINOATLAS_TRAJECTORY src/trajectory/trajectory.cpp src/trajectory/simulate.cpp)
set(KINOATLAS_PLANNING src/planning/problem/problem.cpp src/planning/problem/problem_io.cpp src/planning/problem/problem_validation.cpp
    src/planning/search/motion_tree.cpp src/planning/search/steering.cpp src/planning/search/search_monitor.cpp
    src/planning/search/tree_growth.cpp src/planning/search/atlas_rrt.cpp src/planning/search/paired_search.cpp
    src/planning/gap_closing/gap_closing.cpp src/planning/gap_closing/gap_closing_side.cpp
    src/planning/gap_closing/box_least_squares.cpp src/planning/ompl/ambient_propagation.cpp
    src/planning/planner.cpp src/planning/plan_result.cpp src/planning/check.cpp)
set(KINOATLAS_OPTIMIZATION src/optimization/optimize.cpp src/optimization/seed_grid.cpp src/optimization/transcription.cpp
    src/optimization/mesh_refinement.cpp src/optimization/nlp_solver.cpp src/optimization/plan_and_optimize.cpp)
set(KINOATLAS_EXECUTION src/execution/simulated_robot.cpp src/execution/state_estimator.cpp
    src/execution/computed_torque.cpp src/execution/tracking.cpp src/execution/set_points.cpp)
set(KINOATLAS_IO src/io/json_fields.cpp src/io/trajectory_file.cpp src/io/set_points_file.cpp)
set(KINOATLAS_BENCHMARK src/benchmark/benchmark.cpp src/benchmark/benchmark_grid.cpp src/benchmark/benchmark_file.cpp
    src/benchmark/benchmark_summary.cpp
    src/benchmark/ompl_properties.cpp src/benchmark/ompl_benchmark_log.cpp src/benchmark/benchmark_database.cpp)
set(KINOATLAS_VIEW src/view/sketch.cpp src/view/motion_figures.cpp src/view/svg.cpp src/view/scene.cpp
    src/view/figures_svg.cpp src/view/page.cpp src/view/spatial_page.cpp src/view/spatial_strip.cpp
    src/view/render.cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/page_assets.cpp)
if(KINOATLAS_WITH_OMPL)
  list(APPEND KINOATLAS_PLANNING src/planning/ompl/ompl_planner.cpp)
endif()
if(KINOATLAS_WITH_MUJOCO)
  list(APPEND KINOATLAS_EXECUTION src/execution/mujoco_mjcf.cpp src/execution/mujoco_robot.cpp
       src/execution/spherical_joint.cpp)
endif()

add_library(kinoatlas ${KINOATLAS_CORE} ${KINOATLAS_MODEL} ${KINOATLAS_COLLISION} ${KINOATLAS_MANIFOLD} ${KINOATLAS_TRAJECTORY}
            ${KINOATLAS_PLANNING} ${KINOATLAS_OPTIMIZATION} ${KINOATLAS_EXECUTION} ${KINOATLAS_IO} ${KINOATLAS_BENCHMARK} ${KINOATLAS_VIEW})
add_library(kinoatlas::kinoatlas ALIAS kinoatlas)
if(KINOATLAS_WITH_PYTHON)
  set_target_properties(kinoatlas PROPERTIES POSITION_INDEPENDENT_CODE ON)  # linked into the module
endif()
target_include_directories(kinoatlas
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(kinoatlas SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
# Public headers need Eigen alone; the rest stays inside the library.
target_link_libraries(kinoatlas PUBLIC Eigen3::Eigen Threads::Threads
                      PRIVATE yaml-cpp fmt::fmt fcl Qhull::qhull_r SQLite::SQLite3 $<BUILD_INTERFACE:nlohmann_json::nlohmann_json>)
set_source_files_properties(src/core/version.cpp PROPERTIES COMPILE_DEFINITIONS KINOATLAS_VERSION="${PROJECT_VERSION}")

# The build a program names in its benchmark records: version, commit,
# compiler, build type. The commit is read at every build, so it lives in
# a small library of its own that only the programs link: an edit that
# changes it relinks them, not the library and its tests.
add_custom_target(kinoatlas_build_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.hpp -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/BuildCommit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/build_commit.hpp VERBATIM)
add_library(kinoatlas_build_info STATIC apps/build_info.cpp)
add_dependencies(kinoatlas_build_info kinoatlas_build_commit)
target_include_directories(kinoatlas_build_info PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(kinoatlas_build_info PRIVATE kinoatlas)
target_compile_definitions(kinoatlas_build_info PRIVATE
  KINOATLAS_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}" KINOATLAS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
if(KINOATLAS_WITH_OMPL)
  target_compile_definitions(kinoatlas PRIVATE KINOATLAS_WITH_OMPL)
  target_link_libraries(kinoatlas PRIVATE ${OMPL_LIBRARIES})
  target_include_directories(kinoatlas SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
endif()
if(KINOATLAS_WITH_IPOPT)
  target_compile_definitions(kinoatlas PRIVATE KINOATLAS_WITH_IPOPT)
  target_link_libraries(kinoatlas PRIVATE PkgConfig::ipopt)
endif()
if(KINOATLAS_WITH_MUJOCO)
  target_compile_definitions(kinoatlas PRIVATE KINOATLAS_WITH_MUJOCO)
  target_link_libraries(kinoatlas PRIVATE mujoco::mujoco)
endif()

add_executable(kinoatlas_cli
  apps/kinoatlas.cpp
  apps/cli_common.cpp
  apps/cmd_simulate.cpp
  apps/cmd_plan.cpp
  apps/cmd_check.cpp
  apps/cmd_bench.cpp
  apps/cmd_render.cpp
  apps/cmd_track.cpp
  apps/cmd_problem.cpp
  apps/cmd_export.cpp
  apps/cmd_model.cpp
  apps/cmd_optimize.cpp)
target_link_libraries(kinoatlas_cli PRIVATE kinoatlas kinoatlas_build_info CLI11::CLI11 fmt::fmt)
set_target_properties(kinoatlas_cli PROPERTIES
  OUTPUT_NAME kinoatlas
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(KINOATLAS_WITH_PYTHON)
  add_subdirectory(python)
endif()

add_executable(plan_lift_example examples/plan_lift.cpp)
target_link_libraries(plan_lift_example PRIVATE kinoatlas fmt::fmt)

# cmake --install: headers, the library, the program and a package config,
# so that a project does find_package(kinoatlas CONFIG) and links kinoatlas::kinoatlas.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS kinoatlas EXPORT kinoatlasTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS kinoatlas_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/kinoatlas DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
if(BUILD_SHARED_LIBS)
  set(KINOATLAS_SHARED ON)
else()
  set(KINOATLAS_SHARED OFF)
endif()
set(KINOATLAS_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/kinoatlas)
install(EXPORT kinoatlasTargets NAMESPACE kinoatlas:: DESTINATION ${KINOATLAS_CMAKE_DIR})
configure_package_config_file(cmake/kinoatlasConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/kinoatlasConfig.cmake
                              INSTALL_DESTINATION ${KINOATLAS_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/kinoatlasConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/kinoatlasConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/kinoatlasConfigVersion.cmake
        DESTINATION ${KINOATLAS_CMAKE_DIR})

# The API reference (Doxygen, from the public headers' /// comments):
# `make docs`; with the tests, the api_reference test builds it too.
find_program(KINOATLAS_DOXYGEN doxygen)
if(KINOATLAS_DOXYGEN)
  configure_file(docs/api/Doxyfile.in ${CMAKE_BINARY_DIR}/docs/Doxyfile @ONLY)
  add_custom_target(docs COMMAND ${KINOATLAS_DOXYGEN} ${CMAKE_BINARY_DIR}/docs/Doxyfile
                    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} COMMENT "API reference in docs/api/html" VERBATIM)
endif()

if(KINOATLAS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KINOATLAS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
