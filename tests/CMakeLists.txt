find_package(GTest REQUIRED)
include(GoogleTest)

set(KINOATLAS_TESTS
  test_model_io
  test_kinematics
  test_dynamics
  test_simulation
  test_manifold
  test_atlas
  test_integrator
  test_planner
  test_problem_io
  test_commands
  test_reachable_region
  test_figures
  test_gap_closing
  test_steering
  test_execution
  test_architecture
)
foreach(name ${KINOATLAS_TESTS})
  add_executable(${name} ${name}.cpp test_support.cpp)
  target_link_libraries(${name} PRIVATE kinoatlas GTest::gtest_main nlohmann_json::nlohmann_json fmt::fmt)
  target_compile_definitions(${name} PRIVATE
    KINOATLAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    KINOATLAS_CLI="$<TARGET_FILE:kinoatlas_cli>")
  if(KINOATLAS_WITH_OMPL)
    target_compile_definitions(${name} PRIVATE KINOATLAS_TEST_OMPL)
  endif()
  if(KINOATLAS_WITH_MUJOCO)
    target_compile_definitions(${name} PRIVATE KINOATLAS_TEST_MUJOCO)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30)
endforeach()
add_dependencies(test_model_io kinoatlas_cli)

# The figures in headless Chromium (make deps installs chromium and python3-pil).
add_test(NAME browser_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:kinoatlas_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(browser_test PROPERTIES TIMEOUT 300)

# An outside project builds against the installed package (cmake --install).
add_test(NAME consumer_project
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(consumer_project PROPERTIES TIMEOUT 300)
