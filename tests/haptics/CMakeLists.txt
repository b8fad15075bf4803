# Tests of haptics/. The stand-in HD library (fake_hd) is a shared library the OpenHaptics device dlopens.
add_library(fake_hd SHARED fake_hd/fake_hd.cpp)
target_include_directories(fake_hd PRIVATE ${PROJECT_SOURCE_DIR}/haptics/include ${CMAKE_CURRENT_SOURCE_DIR}/fake_hd)
target_link_libraries(fake_hd PRIVATE kinhaptics::options Threads::Threads)
set_target_properties(fake_hd PROPERTIES CXX_VISIBILITY_PRESET hidden)

add_executable(haptics_tests
  device_test.cpp
  mapping_test.cpp
  force_envelope_test.cpp
  lockfree_test.cpp
  mouse_device_test.cpp
  scripted_hand_test.cpp
  compare_ghost_test.cpp
  safety_test.cpp
  timing_stats_test.cpp
  openhaptics_device_test.cpp
  servo_loop_test.cpp
  servo_loop_stylus_test.cpp
  servo_loop_thread_test.cpp
)
target_include_directories(haptics_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fake_hd)
target_compile_definitions(haptics_tests PRIVATE KINHAPTICS_FAKE_HD_PATH="$<TARGET_FILE:fake_hd>")
add_dependencies(haptics_tests fake_hd)
target_link_libraries(haptics_tests PRIVATE kinhaptics::haptics kinhaptics::options GTest::gtest_main ${CMAKE_DL_LIBS})
gtest_discover_tests(haptics_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS servo)

# Its own binary: it replaces the global operator new / delete to count allocations during ticks.
add_executable(haptics_alloc_tests servo_loop_alloc_test.cpp)
target_link_libraries(haptics_alloc_tests PRIVATE kinhaptics::haptics alloc_counter kinhaptics::options GTest::gtest_main)
gtest_discover_tests(haptics_alloc_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS servo)

# The stand-in Haply board (a pseudo-terminal speaking the board's side of the hAPI protocol), and its tests.
add_library(fake_haply STATIC fake_haply/fake_haply.cpp)
target_include_directories(fake_haply PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/fake_haply)
target_link_libraries(fake_haply PUBLIC Eigen3::Eigen Threads::Threads PRIVATE kinhaptics::options util)

# A process with the Haply open, for the tests of zero torque on SIGINT / SIGTERM.
add_executable(haply_exit_child haply_exit_child.cpp)
target_link_libraries(haply_exit_child PRIVATE kinhaptics::haptics kinhaptics::options)

add_executable(haply_tests haply_pantograph_test.cpp haply_device_test.cpp haply_strict_test.cpp)
target_link_libraries(haply_tests PRIVATE kinhaptics::haptics kinhaptics::options fake_haply GTest::gtest_main)
target_compile_definitions(haply_tests PRIVATE KINHAPTICS_HAPLY_EXIT_CHILD="$<TARGET_FILE:haply_exit_child>")
add_dependencies(haply_tests haply_exit_child)
gtest_discover_tests(haply_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS servo)

add_executable(haply_alloc_tests haply_device_alloc_test.cpp)
target_link_libraries(haply_alloc_tests PRIVATE kinhaptics::haptics alloc_counter kinhaptics::options fake_haply GTest::gtest_main)
gtest_discover_tests(haply_alloc_tests DISCOVERY_MODE PRE_TEST PROPERTIES LABELS servo)
