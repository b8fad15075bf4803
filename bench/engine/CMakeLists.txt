# Benchmarks of engine/: the coupled step against Bullet's bare step (run by hand, see BENCHMARKS.md).
add_executable(engine_bench engine_bench.cpp)
target_include_directories(engine_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../../engine/src)
target_link_libraries(engine_bench PRIVATE kinhaptics::engine kinhaptics::options benchmark::benchmark)

# The coupled step beside MuJoCo's mj_step on the same linkages, in one interleaved run. Only where Debian's
# libmujoco-dev is installed (an optional package, for this benchmark alone: nothing else links MuJoCo).
# Found by its header and library: the package's CMake config names libqhull's headers, which MuJoCo's
# public headers do not need (and Debian does not install with it).
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
find_library(MUJOCO_LIBRARY mujoco)
if(MUJOCO_INCLUDE_DIR AND MUJOCO_LIBRARY)
  add_executable(engine_mujoco_peer mujoco_peer_bench.cpp)
  target_include_directories(engine_mujoco_peer SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
  target_link_libraries(engine_mujoco_peer PRIVATE kinhaptics::engine kinhaptics::options ${MUJOCO_LIBRARY})
else()
  message(STATUS "libmujoco-dev not found: engine_mujoco_peer (the MuJoCo peer benchmark) is not built")
endif()
