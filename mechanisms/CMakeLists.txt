# mechanisms/: analytic kinematics of the serial RR arm and the five-bar. Eigen only.
add_library(kinhaptics_mechanisms STATIC
  src/joint_limits.cpp
  src/serial_arm.cpp
  src/five_bar.cpp
  src/friction.cpp
  src/linkage.cpp
  src/param_fault.cpp
  src/fast_kinematics.cpp
  src/workspace_map.cpp
  src/cell_buffer.cpp
  src/map_fields.cpp
  src/map_contours.cpp
  src/map_labelling.cpp
  src/aspect_path.cpp
)
add_library(kinhaptics::mechanisms ALIAS kinhaptics_mechanisms)
target_include_directories(kinhaptics_mechanisms PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_mechanisms PUBLIC Eigen3::Eigen PRIVATE kinhaptics::options)
