# Benchmarks of engine/: the coupled step against Bullet's bare step (run by hand, see BENCHMARKS.md).
add_executable(engine_bench engine_bench.cpp)
target_include_directories(engine_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../engine/src)
target_link_libraries(engine_bench PRIVATE kinhaptics::engine kinhaptics::options benchmark::benchmark)
