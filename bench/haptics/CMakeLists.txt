# Benchmarks of haptics/ (run by hand; figures in BENCHMARKS.md).
#   haptics_tick_bench: per-tick durations of a whole servo tick (scripted hand, five-bar, dynamic) with
#                       percentiles, then Google Benchmark timings of the same tick.
#                       With the Haply: the servo tick inside the device's I/O thread against the stand-in
#                       board (tests/haptics/fake_haply, compiled in), the board's answer wait on its own.
#   haptics_pty_cost_bench: the exchange's syscalls on a pty alone, against a minimal board (kernel cost).
#   haptics_rt_loop_bench: the real-time loop on its own thread for N seconds (default 10): rate and
#                       period-jitter percentiles.
add_executable(haptics_tick_bench tick_bench.cpp ${PROJECT_SOURCE_DIR}/tests/haptics/fake_haply/fake_haply.cpp)
target_include_directories(haptics_tick_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/haptics/fake_haply)
target_link_libraries(haptics_tick_bench PRIVATE kinhaptics::haptics kinhaptics::options benchmark::benchmark util)
add_executable(haptics_rt_loop_bench rt_loop_bench.cpp)
target_link_libraries(haptics_rt_loop_bench PRIVATE kinhaptics::haptics kinhaptics::options)
add_executable(haptics_pty_cost_bench pty_cost_bench.cpp)
target_link_libraries(haptics_pty_cost_bench PRIVATE kinhaptics::options Threads::Threads util)
