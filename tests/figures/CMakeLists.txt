# Tests of figures/. figures_tests: the figure module and the PNG writer (Cairo itself for the test that sets
# a clip on a figure's context, Figure::cairo(); zlib's inflate as an independent decoder of the PNG
# streams), the report's figure and the paper's line figures and drawings (paper_plot.h).
add_executable(figures_tests
  figure_test.cpp
  report_plot_test.cpp
  paper_plot_test.cpp
)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
pkg_check_modules(ZLIB REQUIRED IMPORTED_TARGET zlib)
target_link_libraries(figures_tests PRIVATE kinhaptics::figures kinhaptics::options test_util GTest::gtest_main
  PkgConfig::CAIRO PkgConfig::ZLIB)
gtest_discover_tests(figures_tests DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT "${KINHAPTICS_TEST_ENV}")

# map_image_test: the map rasterizer (map_image.cpp) and the `kinhaptics map` verb end to end through the
# headless binary.
add_executable(map_image_test ${CMAKE_CURRENT_LIST_DIR}/map_image_test.cpp)
target_link_libraries(map_image_test PRIVATE kinhaptics::figures kinhaptics::mechanisms kinhaptics::options
  test_util nlohmann_json::nlohmann_json GTest::gtest_main)
target_compile_definitions(map_image_test PRIVATE
  KINHAPTICS_MAP_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/map_image_test_tmp")
add_dependencies(map_image_test kinhaptics-headless)
gtest_discover_tests(map_image_test DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT "${KINHAPTICS_TEST_ENV}")

# figure_verbs_test: `plot trajectory` (trajectory_plot.h, the paper's Figs. 12 and 13), `compare --plot`
# and the docs-images test (tools/make-figures.sh against docs/images).
add_executable(figure_verbs_test ${CMAKE_CURRENT_LIST_DIR}/trajectory_plot_test.cpp ${CMAKE_CURRENT_LIST_DIR}/docs_images_test.cpp)
target_link_libraries(figure_verbs_test PRIVATE kinhaptics::figures kinhaptics::scenes kinhaptics::mechanisms
  kinhaptics::options test_util nlohmann_json::nlohmann_json GTest::gtest_main)
add_dependencies(figure_verbs_test kinhaptics-headless)
gtest_discover_tests(figure_verbs_test DISCOVERY_MODE PRE_TEST PROPERTIES ENVIRONMENT "${KINHAPTICS_TEST_ENV}")
