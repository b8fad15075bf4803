# map_image_test: the map rasterizer (cli/src/map_image.cpp, private to cli/) and the `kinhaptics map`
# verb end to end through the headless binary. Included from tests/scenes/CMakeLists.txt.
add_executable(map_image_test ${CMAKE_CURRENT_LIST_DIR}/map_image_test.cpp)
target_include_directories(map_image_test PRIVATE ${PROJECT_SOURCE_DIR}/cli/src)
target_link_libraries(map_image_test PRIVATE kinhaptics::cli kinhaptics::mechanisms kinhaptics::options
  PkgConfig::STB nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(map_image_test PRIVATE
  KINHAPTICS_HEADLESS_BIN="$<TARGET_FILE:kinhaptics-headless>"
  KINHAPTICS_MAP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/map_image_test_tmp")
add_dependencies(map_image_test kinhaptics-headless)
gtest_discover_tests(map_image_test DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT "${KINHAPTICS_SCENES_TEST_ENV}")

# figure_verbs_test: `plot trajectory` (cli/src/trajectory_plot.h, the paper's Figs. 12 and 13) and the
# docs-images test (tools/make-figures.sh against docs/images).
add_executable(figure_verbs_test ${CMAKE_CURRENT_LIST_DIR}/trajectory_plot_test.cpp ${CMAKE_CURRENT_LIST_DIR}/docs_images_test.cpp)
target_include_directories(figure_verbs_test PRIVATE ${PROJECT_SOURCE_DIR}/cli/src)
target_link_libraries(figure_verbs_test PRIVATE kinhaptics::cli kinhaptics::scenes kinhaptics::mechanisms
  kinhaptics::options PkgConfig::STB nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(figure_verbs_test PRIVATE
  KINHAPTICS_HEADLESS_BIN="$<TARGET_FILE:kinhaptics-headless>"
  KINHAPTICS_SCENES_SOURCE_DIR="${PROJECT_SOURCE_DIR}/scenes")
add_dependencies(figure_verbs_test kinhaptics-headless)
gtest_discover_tests(figure_verbs_test DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT "${KINHAPTICS_SCENES_TEST_ENV}")
