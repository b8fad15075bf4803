# Benchmarks of mechanisms/: kinematics per call and the full workspace map (run by hand, see BENCHMARKS.md).
add_executable(kinematics_bench kinematics_bench.cpp)
target_link_libraries(kinematics_bench PRIVATE kinhaptics::mechanisms kinhaptics::options benchmark::benchmark)
add_executable(workspace_map_bench workspace_map_bench.cpp)
target_link_libraries(workspace_map_bench PRIVATE kinhaptics::mechanisms kinhaptics::options benchmark::benchmark)
