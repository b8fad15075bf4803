# fuzz/: libFuzzer targets (clang only; KINHAPTICS_FUZZ=ON, preset `fuzz`, build dir build-fuzz) for every
# input parser: scene files, results files, GUI scripts, the CLI's numbers. Built with ASan + UBSan; run by
# tools/fuzz.sh for a fixed budget each, seeded from the shipped files and the tests' data (fuzz/README.md).
# Only what a target needs is compiled: mechanisms and engine (engine::Validate) as libraries, and the
# scenes / cli / gui sources each target uses, listed per target.
set(scenes_src ${PROJECT_SOURCE_DIR}/scenes/src)
set(text_src ${PROJECT_SOURCE_DIR}/text/src)
set(evaluation_src ${PROJECT_SOURCE_DIR}/evaluation/src)
set(cli_src ${PROJECT_SOURCE_DIR}/cli/src)
file(READ ${PROJECT_SOURCE_DIR}/scenes/default.toml KINHAPTICS_DEFAULT_SCENE_TEXT)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/default.toml)
configure_file(${scenes_src}/default_scene.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp @ONLY)

function(kinhaptics_fuzz_target name)
  add_executable(${name} ${name}.cpp ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/text/include ${PROJECT_SOURCE_DIR}/evaluation/include
    ${PROJECT_SOURCE_DIR}/scenes/include ${scenes_src})
  target_link_libraries(${name} PRIVATE kinhaptics::options)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

kinhaptics_fuzz_target(fuzz_scene ${scenes_src}/scene.cpp ${scenes_src}/params.cpp ${text_src}/number_text.cpp
  ${text_src}/input_file.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/default_scene.cpp)
target_link_libraries(fuzz_scene PRIVATE kinhaptics::engine PkgConfig::TOMLPP)

# The results name the device kinds (haptics/device.h: ToString and ParseDeviceKind in device.cpp).
kinhaptics_fuzz_target(fuzz_results ${evaluation_src}/results.cpp ${text_src}/input_file.cpp
  ${PROJECT_SOURCE_DIR}/haptics/src/device.cpp)
target_include_directories(fuzz_results PRIVATE ${PROJECT_SOURCE_DIR}/haptics/include)
target_link_libraries(fuzz_results PRIVATE kinhaptics::engine)

# The script parser checks `set` keys against the parameter table (params.cpp, engine::SimulationParams).
kinhaptics_fuzz_target(fuzz_script ${PROJECT_SOURCE_DIR}/gui/src/script.cpp ${text_src}/input_file.cpp
  ${text_src}/number_text.cpp ${scenes_src}/params.cpp)
target_include_directories(fuzz_script PRIVATE ${PROJECT_SOURCE_DIR}/gui/src)
target_link_libraries(fuzz_script PRIVATE kinhaptics::engine)

kinhaptics_fuzz_target(fuzz_numbers ${cli_src}/cli_numbers.cpp ${text_src}/number_text.cpp)
target_include_directories(fuzz_numbers PRIVATE ${PROJECT_SOURCE_DIR}/cli/include ${cli_src})
target_link_libraries(fuzz_numbers PRIVATE CLI11::CLI11)

# The flags' checks and the outputs' same-file check (which reads a results file's head: results.cpp).
kinhaptics_fuzz_target(fuzz_flags ${cli_src}/flag_checks.cpp ${cli_src}/output_paths.cpp ${cli_src}/cli_numbers.cpp
  ${text_src}/number_text.cpp ${evaluation_src}/results.cpp ${text_src}/input_file.cpp
  ${PROJECT_SOURCE_DIR}/haptics/src/device.cpp)
target_include_directories(fuzz_flags PRIVATE ${PROJECT_SOURCE_DIR}/cli/include ${cli_src}
  ${PROJECT_SOURCE_DIR}/haptics/include)
target_link_libraries(fuzz_flags PRIVATE CLI11::CLI11 kinhaptics::engine)
