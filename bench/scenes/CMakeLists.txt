# Benchmarks of scenes/: the headless runner against real time (run by hand, see BENCHMARKS.md).
add_executable(scenes_bench runner_bench.cpp)
target_link_libraries(scenes_bench PRIVATE kinhaptics::scenes kinhaptics::options benchmark::benchmark)

# The map verb's cost: the map against its figure.
add_executable(map_figure_bench map_figure_bench.cpp)
target_include_directories(map_figure_bench PRIVATE ${PROJECT_SOURCE_DIR}/cli/src)
target_link_libraries(map_figure_bench PRIVATE kinhaptics::cli kinhaptics::mechanisms kinhaptics::options
  benchmark::benchmark)
