add_executable(mechanisms_tests
  serial_arm_test.cpp
  five_bar_test.cpp
  joint_limits_test.cpp
  friction_test.cpp
)
target_link_libraries(mechanisms_tests PRIVATE kinhaptics::mechanisms kinhaptics::options GTest::gtest_main)
gtest_discover_tests(mechanisms_tests DISCOVERY_MODE PRE_TEST)
