find_package(GTest REQUIRED)
include(GoogleTest)

# The suite mirrors the library's layers (src/), with the robots' and the
# command line's tests in folders of their own.
set(KINOATLAS_TESTS
  core/test_box_quadratic core/test_fork_join core/test_point_index core/test_nearest_index core/test_output_file
  model/test_model_io model/test_kinematics model/test_dynamics model/test_spatial_model model/test_task_space
  model/test_reachable_region model/test_mjcf
  collision/test_collisions
  manifold/test_manifold manifold/test_metric manifold/test_atlas manifold/test_integrator
  trajectory/test_simulation
  planning/test_planner planning/test_problem_io planning/test_gap_closing planning/test_steering
  planning/test_motion_tree planning/test_planning_api planning/test_ompl_adapter
  optimization/test_optimize
  execution/test_execution execution/test_set_points
  io/test_trajectory_file
  benchmark/test_benchmark_records
  view/test_figures
  robots/test_three_rrr robots/test_delta robots/test_gough_stewart
  cli/test_commands cli/test_hostile_input
  architecture/test_layers architecture/test_allocations
)
foreach(path ${KINOATLAS_TESTS})
  get_filename_component(name ${path} NAME)
  add_executable(${name} ${path}.cpp test_support.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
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
  if(KINOATLAS_SANITIZE)
    target_compile_definitions(${name} PRIVATE KINOATLAS_TEST_SANITIZED)
  endif()
  gtest_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} DISCOVERY_TIMEOUT 30)
endforeach()
add_dependencies(test_model_io kinoatlas_cli)
add_dependencies(test_mjcf kinoatlas_cli)
target_link_libraries(test_set_points PRIVATE yaml-cpp)
target_include_directories(test_optimize PRIVATE ${PROJECT_SOURCE_DIR}/src)  # the transcription itself
if(KINOATLAS_WITH_MUJOCO)
  target_link_libraries(test_mjcf PRIVATE mujoco::mujoco)  # simulates the MJCF files themselves
endif()  # reads the YAML documents back
target_link_libraries(test_benchmark_records PRIVATE SQLite::SQLite3)  # opens the databases

# The figures in headless Chromium (make deps installs chromium and python3-pil).
add_test(NAME browser_test
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:kinoatlas_cli> ${PROJECT_SOURCE_DIR})
set_tests_properties(browser_test PROPERTIES TIMEOUT 300)

# An outside project builds against the installed package (cmake --install).
add_test(NAME consumer_project
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(consumer_project PROPERTIES TIMEOUT 300 ENVIRONMENT "PYTHON=${Python3_EXECUTABLE}")

# The Python package with pytest (make deps installs python3-pytest and
# python3-numpy); skipped, saying why, with an interpreter that lacks them,
# unless KINOATLAS_REQUIRE_PYTHON_TESTS (the Makefile's builds).
if(KINOATLAS_WITH_PYTHON)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import numpy, pytest" RESULT_VARIABLE kinoatlas_python_test_deps
                  OUTPUT_QUIET ERROR_QUIET)
  if(NOT kinoatlas_python_test_deps EQUAL 0 AND KINOATLAS_REQUIRE_PYTHON_TESTS)
    message(FATAL_ERROR "${Python3_EXECUTABLE} cannot import numpy and pytest, and the Python tests are required "
                        "(Debian: python3-numpy python3-pytest)")
  elseif(KINOATLAS_REQUIRE_PYTHON_TESTS)
    # The export's test reads its documents as ROS messages; elsewhere it is skipped.
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import yaml, genpy, trajectory_msgs.msg"
                    RESULT_VARIABLE kinoatlas_python_ros_deps OUTPUT_QUIET ERROR_QUIET)
    if(NOT kinoatlas_python_ros_deps EQUAL 0)
      message(FATAL_ERROR "${Python3_EXECUTABLE} cannot import yaml and trajectory_msgs, and the Python tests are "
                          "required (Debian: python3-yaml python3-trajectory-msgs)")
    endif()
  elseif(NOT kinoatlas_python_test_deps EQUAL 0)
    message(STATUS "kinoatlas: Python tests skipped: ${Python3_EXECUTABLE} cannot import numpy and pytest "
                   "(Debian: python3-numpy python3-pytest, and -DPython3_EXECUTABLE=/usr/bin/python3)")
  endif()
endif()
if(KINOATLAS_WITH_PYTHON AND kinoatlas_python_test_deps EQUAL 0)
  add_test(NAME python_tests
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_tests PROPERTIES TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;KINOATLAS_CLI=$<TARGET_FILE:kinoatlas_cli>")
  add_test(NAME python_example
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/plan_throw.py --seed 3 --out-dir ${CMAKE_CURRENT_BINARY_DIR}/python_example
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_example PROPERTIES TIMEOUT 300 ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
endif()

# The API reference builds without a warning (make deps installs doxygen).
if(NOT KINOATLAS_DOXYGEN)
  message(FATAL_ERROR "the tests need doxygen for the api_reference test (Debian: doxygen)")
endif()
add_test(NAME api_reference COMMAND ${KINOATLAS_DOXYGEN} ${PROJECT_BINARY_DIR}/docs/Doxyfile
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# Every C++ file in the style of .clang-format (make deps installs clang-format).
add_test(NAME format_check COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/format_check.sh ${PROJECT_SOURCE_DIR})

find_package(Python3 COMPONENTS Interpreter REQUIRED)

# No function over 70 lines (docs/DESIGN.md: functions that fit on a screen).
add_test(NAME function_length COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/function_length.py ${PROJECT_SOURCE_DIR})

# docs/RESULTS.md is what its records in docs/results/ give (scripts/results.py).
add_test(NAME results_doc
         COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/results.py --check
                 --kinoatlas $<TARGET_FILE:kinoatlas_cli> --doc ${PROJECT_SOURCE_DIR}/docs/RESULTS.md)

# Hostile input: the mutation fuzzer of every command's files and options
# (standard-library Python), and libFuzzer on the readers when built with clang.
add_test(NAME input_fuzz
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/mutate_inputs.py
                 --cli $<TARGET_FILE:kinoatlas_cli> --source ${PROJECT_SOURCE_DIR}
                 --cases ${KINOATLAS_FUZZ_CASES} --bound ${KINOATLAS_FUZZ_BOUND} --seed 1)
set_tests_properties(input_fuzz PROPERTIES TIMEOUT 900)

# Two shards of a bench grid with GNU parallel, merged, against one process.
add_test(NAME bench_shards
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/shard_test.sh $<TARGET_FILE:kinoatlas_cli> ${PROJECT_SOURCE_DIR} ${Python3_EXECUTABLE})
set_tests_properties(bench_shards PROPERTIES TIMEOUT 900)

if(KINOATLAS_FUZZ)
  set(fuzz_seeds_model ${PROJECT_SOURCE_DIR}/models/pendulum.yaml ${PROJECT_SOURCE_DIR}/models/four_bar.yaml
      ${PROJECT_SOURCE_DIR}/models/five_bar.yaml)
  set(fuzz_seeds_problem ${PROJECT_SOURCE_DIR}/problems/pendulum_swing_up.yaml
      ${PROJECT_SOURCE_DIR}/problems/four_bar_lift.yaml)
  set(fuzz_seeds_trajectory ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/pendulum_motion.json)
  set(index 1)
  foreach(reader model problem trajectory)
    add_executable(fuzz_${reader} fuzz/fuzz_readers.cpp)
    target_compile_definitions(fuzz_${reader} PRIVATE KINOATLAS_FUZZ_TARGET=${index}
                               KINOATLAS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${reader} PRIVATE kinoatlas)
    add_test(NAME libfuzzer_${reader}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_libfuzzer.sh $<TARGET_FILE:fuzz_${reader}> 10000
                     ${fuzz_seeds_${reader}})
    set_tests_properties(libfuzzer_${reader} PROPERTIES TIMEOUT 300)
    math(EXPR index "${index} + 1")
  endforeach()
  # The trajectory reader at large sizes: a seed of 20,000 samples (about
  # 1.5 MB) and inputs of up to 4 MB.
  set(long_seed ${CMAKE_CURRENT_BINARY_DIR}/long_motion.json)
  add_custom_command(OUTPUT ${long_seed}
                     COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/long_trajectory.py
                             ${fuzz_seeds_trajectory} ${long_seed} 20000
                     DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/long_trajectory.py ${fuzz_seeds_trajectory})
  add_custom_target(fuzz_long_seed ALL DEPENDS ${long_seed})
  add_test(NAME libfuzzer_trajectory_long
           COMMAND env FUZZ_MAX_LEN=4194304 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_libfuzzer.sh
                   $<TARGET_FILE:fuzz_trajectory> 300 ${long_seed})
  set_tests_properties(libfuzzer_trajectory_long PROPERTIES TIMEOUT 300)
endif()
