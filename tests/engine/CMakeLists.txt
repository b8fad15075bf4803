# Tests of engine/. The private headers of engine/src are visible here (test hooks); Bullet is not.
add_executable(engine_tests
  friction_proxy_test.cpp
  kinematic_clamp_test.cpp
  multibody_model_test.cpp
  obstacles_test.cpp
  simulation_test.cpp
)
target_include_directories(engine_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../engine/src)
target_link_libraries(engine_tests PRIVATE kinhaptics::engine alloc_counter kinhaptics::options GTest::gtest_main)
gtest_discover_tests(engine_tests DISCOVERY_MODE PRE_TEST)
