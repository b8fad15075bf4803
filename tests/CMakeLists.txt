# One folder per layer, one test file per source file. GUI tests are the only ones that open a window.
add_subdirectory(mechanisms)
add_subdirectory(engine)
add_subdirectory(haptics)
add_subdirectory(scenes)
if(KINHAPTICS_BUILD_GUI)
  add_subdirectory(gui)
endif()
