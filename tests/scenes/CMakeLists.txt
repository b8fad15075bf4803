# Tests of scenes/: scene files and the parameter table, the default study cases' claims, the runner, the
# lesson check and the comparison of behaviours.
add_executable(scenes_tests
  scene_test.cpp
  params_test.cpp
  default_scene_test.cpp
  runner_test.cpp
  runner_obstacles_test.cpp
  lesson_check_test.cpp
  compare_test.cpp
  force_envelope_run_test.cpp
  lean_test.cpp
  lesson_figures_test.cpp
)
target_link_libraries(scenes_tests PRIVATE kinhaptics::scenes kinhaptics::mechanisms kinhaptics::options test_util
  GTest::gtest_main nlohmann_json::nlohmann_json)
add_dependencies(scenes_tests kinhaptics-headless)
gtest_discover_tests(scenes_tests DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT "${KINHAPTICS_TEST_ENV}")
