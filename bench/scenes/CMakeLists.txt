# Benchmarks of scenes/: the headless runner against real time (run by hand, see BENCHMARKS.md).
add_executable(scenes_bench runner_bench.cpp)
target_link_libraries(scenes_bench PRIVATE kinhaptics::scenes kinhaptics::options benchmark::benchmark)
