# Tests of scenes/: scene files, the default study cases' claims, the runner, the results log, the report
# and the CLI's run / report verbs (through the headless binary).
add_executable(scenes_tests
  scene_test.cpp
  params_test.cpp
  default_scene_test.cpp
  runner_test.cpp
  runner_obstacles_test.cpp
  lesson_check_test.cpp
  results_test.cpp
  input_file_test.cpp
  number_text_test.cpp
  report_test.cpp
  report_plot_test.cpp
  cli_run_test.cpp
  cli_outputs_test.cpp
  cli_bounds_test.cpp
  results_roundtrip_test.cpp
  cli_report_test.cpp
  compare_test.cpp
  trial_recorder_test.cpp
  figure_test.cpp
  force_envelope_run_test.cpp
  lean_test.cpp
  lesson_figures_test.cpp
)
# Cairo itself for figure_test, which sets a clip on a figure's context (Figure::cairo()); zlib's inflate as
# an independent decoder of the PNG encoder's streams.
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
target_link_libraries(scenes_tests PRIVATE kinhaptics::scenes kinhaptics::mechanisms kinhaptics::options
  GTest::gtest_main PkgConfig::STB PkgConfig::CAIRO PkgConfig::ZLIB nlohmann_json::nlohmann_json)
target_compile_definitions(scenes_tests PRIVATE
  KINHAPTICS_HEADLESS_BIN="$<TARGET_FILE:kinhaptics-headless>"
  KINHAPTICS_SCENES_SOURCE_DIR="${PROJECT_SOURCE_DIR}/scenes"
  KINHAPTICS_SCENES_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(scenes_tests kinhaptics-headless)
# ASan builds: fontconfig's process-lifetime font list is not a leak of ours (lsan_fontconfig.supp).
set(KINHAPTICS_SCENES_TEST_ENV "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan_fontconfig.supp:print_suppressions=0")
gtest_discover_tests(scenes_tests DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT "${KINHAPTICS_SCENES_TEST_ENV}")

include(${CMAKE_CURRENT_SOURCE_DIR}/map_image.cmake OPTIONAL)
