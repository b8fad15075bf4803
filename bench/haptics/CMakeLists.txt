# Benchmarks of haptics/ (run by hand; figures in BENCHMARKS.md).
#   haptics_tick_bench: per-tick durations of a whole servo tick (scripted hand, five-bar, dynamic) with
#                       percentiles, then Google Benchmark timings of the same tick.
#   haptics_rt_loop_bench: the real-time loop on its own thread for N seconds (default 10): rate and
#                       period-jitter percentiles.
add_executable(haptics_tick_bench tick_bench.cpp)
target_link_libraries(haptics_tick_bench PRIVATE kinhaptics::haptics kinhaptics::options benchmark::benchmark)
add_executable(haptics_rt_loop_bench rt_loop_bench.cpp)
target_link_libraries(haptics_rt_loop_bench PRIVATE kinhaptics::haptics kinhaptics::options)
