add_executable(mechanisms_tests
  serial_arm_test.cpp
  five_bar_test.cpp
  joint_limits_test.cpp
  friction_test.cpp
  fast_kinematics_test.cpp
  fast_atan2_test.cpp
  workspace_map_test.cpp
  aspect_convergence_test.cpp
  aspect_path_test.cpp
  linkage_test.cpp
  cell_buffer_test.cpp
)
target_link_libraries(mechanisms_tests PRIVATE kinhaptics::mechanisms kinhaptics::options GTest::gtest_main)
gtest_discover_tests(mechanisms_tests DISCOVERY_MODE PRE_TEST)

# Replaces the global operator new to count allocations, so it gets a binary of its own.
add_executable(mechanisms_alloc_tests workspace_map_alloc_test.cpp)
target_link_libraries(mechanisms_alloc_tests PRIVATE kinhaptics::mechanisms alloc_counter kinhaptics::options GTest::gtest_main)
gtest_discover_tests(mechanisms_alloc_tests DISCOVERY_MODE PRE_TEST)
