# One folder per layer, one test file per source file. GUI tests are the only ones that open a window.
# ASan builds: fontconfig's process-lifetime font list is not a leak of ours (common/lsan_fontconfig.supp); the
# tests that draw figures, or run a verb that does, run with it.
set(KINHAPTICS_TEST_ENV
  "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/common/lsan_fontconfig.supp:print_suppressions=0")
add_subdirectory(common)
add_subdirectory(text)
add_subdirectory(mechanisms)
add_subdirectory(engine)
add_subdirectory(haptics)
add_subdirectory(evaluation)
add_subdirectory(scenes)
add_subdirectory(figures)
add_subdirectory(cli)
if(KINHAPTICS_BUILD_GUI)
  add_subdirectory(gui)
endif()

# The clone is complete: its conventions live in docs/CONVENTIONS.md and nothing points outside the repository.
add_test(NAME docs_self_contained
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/self_contained.cmake)

# The layers' include directions (mechanisms <- engine <- haptics <- scenes <- cli <- gui): none points up.
add_test(NAME layers_include_down
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/layers.cmake)
