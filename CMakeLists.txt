cmake_minimum_required(VERSION 3.25)
project(kinoatlas VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(KINOATLAS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(KINOATLAS_BUILD_BENCH "Build the Google Benchmark programs" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
# MuJoCo, the independent simulator of `track --engine mujoco`; its CMake
# config needs Qhull and OpenGL's development files to be present.
find_package(mujoco REQUIRED)
# OMPL, for its control planners side by side with ours (ompl_planner.hpp).
find_package(ompl REQUIRED)
# nanoflann is header-only and Debian ships no CMake config for it.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)

add_compile_options(-Wall -Wextra)

# The page's template and script are embedded into the library, so that a
# rendered page needs nothing but itself.
file(READ src/page/page.html KINOATLAS_PAGE_HTML)
file(READ src/page/page.js KINOATLAS_PAGE_JS)
configure_file(src/page/page_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/page_assets.cpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS src/page/page.html src/page/page.js)

add_library(kinoatlas
  src/error.cpp
  src/yaml_fields.cpp
  src/model_io.cpp
  src/kinematics.cpp
  src/closure.cpp
  src/dynamics.cpp
  src/projection.cpp
  src/manifold.cpp
  src/chart.cpp
  src/point_index.cpp
  src/atlas.cpp
  src/metric.cpp
  src/problem_io.cpp
  src/motion_tree.cpp
  src/planner.cpp
  src/steering.cpp
  src/gap_closing.cpp
  src/state_estimator.cpp
  src/engine.cpp
  src/mujoco_engine.cpp
  src/tracking.cpp
  src/ompl_planner.cpp
  src/check.cpp
  src/benchmark.cpp
  src/integrator.cpp
  src/simulation.cpp
  src/trajectory_io.cpp
  src/workspace.cpp
  src/sketch.cpp
  src/motion_figures.cpp
  src/svg.cpp
  src/scene.cpp
  src/figures_svg.cpp
  src/page.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/page_assets.cpp
)
target_include_directories(kinoatlas PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_include_directories(kinoatlas SYSTEM PUBLIC ${NANOFLANN_INCLUDE_DIR})
target_link_libraries(kinoatlas PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json fmt::fmt Threads::Threads)
target_link_libraries(kinoatlas PRIVATE mujoco::mujoco ${OMPL_LIBRARIES})
target_include_directories(kinoatlas SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})

add_executable(kinoatlas_cli
  apps/kinoatlas.cpp
  apps/cli_common.cpp
  apps/cmd_simulate.cpp
  apps/cmd_plan.cpp
  apps/cmd_check.cpp
  apps/cmd_bench.cpp
  apps/cmd_render.cpp
  apps/cmd_track.cpp)
target_link_libraries(kinoatlas_cli PRIVATE kinoatlas CLI11::CLI11)
set_target_properties(kinoatlas_cli PROPERTIES
  OUTPUT_NAME kinoatlas
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

add_executable(plan_lift_example examples/plan_lift.cpp)
target_link_libraries(plan_lift_example PRIVATE kinoatlas)

if(KINOATLAS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(KINOATLAS_BUILD_BENCH)
  add_subdirectory(bench)
endif()
