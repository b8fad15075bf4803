# cli/: the `kinhaptics` command line (CLI11): one file per verb, the figures only the verbs draw (the map's
# and the comparison's), and kinhaptics-headless, the command line without the GUI.
# kinhaptics_cli: the verbs (RunCli) and GuiOptions, the GUI's entry point's options; gui/ links it for main.
# Layers: mechanisms <- engine <- haptics <- scenes <- cli <- gui.
add_library(kinhaptics_cli STATIC
  src/cli.cpp
  src/cli_numbers.cpp
  src/cli_params.cpp
  src/cli_kinematics.cpp
  src/cli_map.cpp
  src/cli_run.cpp
  src/cli_report.cpp
  src/cli_compare.cpp
  src/cli_plot.cpp
  src/cli_check.cpp
  src/output_paths.cpp
  src/flag_checks.cpp
)
add_library(kinhaptics::cli ALIAS kinhaptics_cli)
target_include_directories(kinhaptics_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_cli
  PUBLIC kinhaptics::mechanisms kinhaptics::scenes kinhaptics::figures kinhaptics::evaluation kinhaptics::text
  PRIVATE kinhaptics::options CLI11::CLI11 nlohmann_json::nlohmann_json)

add_executable(kinhaptics-headless src/main_headless.cpp)
target_link_libraries(kinhaptics-headless PRIVATE kinhaptics::cli kinhaptics::options)
if(NOT KINHAPTICS_BUILD_GUI)
  # Without the GUI, `kinhaptics` is the headless binary under its usual name.
  add_executable(kinhaptics src/main_headless.cpp)
  target_link_libraries(kinhaptics PRIVATE kinhaptics::cli kinhaptics::options)
endif()
