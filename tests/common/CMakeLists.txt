# Shared by the test binaries. alloc_counter: the replaced global operator new that the *_alloc tests count
# with (alloc_counter.h); an OBJECT library, so that its operators are linked into every binary that uses it.
add_library(alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(alloc_counter PRIVATE kinhaptics::options)

# test_util: the helpers every folder's tests share (test_util.h: the headless binary, temporary files, the
# shipped scenes; figure_check.h: written figures decoded and parsed), with the paths they name.
add_library(test_util INTERFACE)
target_include_directories(test_util INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(test_util INTERFACE PkgConfig::STB)
target_compile_definitions(test_util INTERFACE
  KINHAPTICS_HEADLESS_BIN="$<TARGET_FILE:kinhaptics-headless>"
  KINHAPTICS_SCENES_SOURCE_DIR="${PROJECT_SOURCE_DIR}/scenes"
  KINHAPTICS_SCENES_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/scenes/data")
