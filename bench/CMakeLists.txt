# Benchmarks: Google Benchmark binaries and bench tools, run by hand (see BENCHMARKS.md), never by the tests.
add_subdirectory(mechanisms)
add_subdirectory(engine)
add_subdirectory(haptics)
add_subdirectory(scenes)
add_subdirectory(figures)
if(KINHAPTICS_BUILD_GUI)
  add_subdirectory(gui)
endif()
