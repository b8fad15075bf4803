# haptics/: devices (mouse, scripted hand, OpenHaptics through dlopen), the 1 kHz servo loop and safety.
add_library(kinhaptics_haptics STATIC
  src/device.cpp
  src/mapping.cpp
  src/force_envelope.cpp
  src/mouse_device.cpp
  src/scripted_hand.cpp
  src/openhaptics_device.cpp
  src/haply_pantograph.cpp
  src/haply_device.cpp
  src/haply_protocol.cpp
  src/exit_guard.cpp
  src/frame_link.cpp
  src/safety.cpp
  src/timing_stats.cpp
  src/servo_loop.cpp
  src/compare_ghost.cpp
)
add_library(kinhaptics::haptics ALIAS kinhaptics_haptics)
target_include_directories(kinhaptics_haptics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_haptics
  PUBLIC kinhaptics::engine Eigen3::Eigen Threads::Threads
  PRIVATE kinhaptics::options ${CMAKE_DL_LIBS})
