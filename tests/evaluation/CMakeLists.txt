# Tests of evaluation/: the trial recorder, the results log (and that it reads back whatever the runner
# appends), the report and its statistics.
add_executable(evaluation_tests
  results_test.cpp
  results_roundtrip_test.cpp
  report_test.cpp
  trial_recorder_test.cpp
)
target_link_libraries(evaluation_tests PRIVATE kinhaptics::evaluation kinhaptics::scenes kinhaptics::options test_util
  GTest::gtest_main nlohmann_json::nlohmann_json)
gtest_discover_tests(evaluation_tests DISCOVERY_MODE PRE_TEST)
