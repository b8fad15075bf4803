# Tests of cli/: the verbs through the headless binary (the figure verbs' tests sit in tests/figures:
# map_image_test, figure_verbs_test; `check` and `compare` in tests/scenes: lesson_check_test, compare_test).
add_executable(cli_kinematics_test cli_kinematics_test.cpp)
target_link_libraries(cli_kinematics_test PRIVATE kinhaptics::options GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cli_kinematics_test PRIVATE KINHAPTICS_HEADLESS="$<TARGET_FILE:kinhaptics-headless>")
add_dependencies(cli_kinematics_test kinhaptics-headless)
gtest_discover_tests(cli_kinematics_test DISCOVERY_MODE PRE_TEST)

# The parameter flags through the parameter table (cli_params.cpp); links scenes for FindParam.
add_executable(cli_params_test cli_params_test.cpp)
target_link_libraries(cli_params_test PRIVATE kinhaptics::scenes kinhaptics::options test_util GTest::gtest_main)
add_dependencies(cli_params_test kinhaptics-headless)
gtest_discover_tests(cli_params_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})

# cli_tests: `run` and its outputs, the same-file checks of every verb with outputs, the bounds on what a verb
# takes (sizes, times, FIFOs), and `report`.
add_executable(cli_tests
  cli_run_test.cpp
  cli_outputs_test.cpp
  cli_bounds_test.cpp
  cli_report_test.cpp
)
target_link_libraries(cli_tests PRIVATE kinhaptics::evaluation kinhaptics::text kinhaptics::options test_util
  GTest::gtest_main nlohmann_json::nlohmann_json)
add_dependencies(cli_tests kinhaptics-headless)
gtest_discover_tests(cli_tests DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT "${KINHAPTICS_TEST_ENV}")
