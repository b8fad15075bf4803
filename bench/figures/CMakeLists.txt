# Benchmarks of figures/ (run by hand, see BENCHMARKS.md). The map verb's cost: the map against its figure.
add_executable(map_figure_bench map_figure_bench.cpp)
target_link_libraries(map_figure_bench PRIVATE kinhaptics::figures kinhaptics::mechanisms kinhaptics::options
  benchmark::benchmark)
