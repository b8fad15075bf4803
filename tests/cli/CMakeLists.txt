# Tests of cli/: the verbs through the headless binary (more verbs' tests sit in tests/scenes: cli_run_test,
# cli_report_test, map_image_test, compare_test, lesson_check_test).
add_executable(cli_kinematics_test cli_kinematics_test.cpp)
target_link_libraries(cli_kinematics_test PRIVATE kinhaptics::options GTest::gtest_main nlohmann_json::nlohmann_json)
target_compile_definitions(cli_kinematics_test PRIVATE KINHAPTICS_HEADLESS="$<TARGET_FILE:kinhaptics-headless>")
add_dependencies(cli_kinematics_test kinhaptics-headless)
gtest_discover_tests(cli_kinematics_test DISCOVERY_MODE PRE_TEST)

# The parameter flags through the parameter table (cli_params.cpp); links scenes for FindParam.
add_executable(cli_params_test cli_params_test.cpp)
target_link_libraries(cli_params_test PRIVATE kinhaptics::scenes kinhaptics::options GTest::gtest_main)
target_compile_definitions(cli_params_test PRIVATE KINHAPTICS_HEADLESS_BIN="$<TARGET_FILE:kinhaptics-headless>"
  KINHAPTICS_SCENES_SOURCE_DIR="${PROJECT_SOURCE_DIR}/scenes")  # tests/scenes/test_util.h
add_dependencies(cli_params_test kinhaptics-headless)
gtest_discover_tests(cli_params_test DISCOVERY_MODE PRE_TEST WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
