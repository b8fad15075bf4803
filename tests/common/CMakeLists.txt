# Shared by the test binaries. alloc_counter: the replaced global operator new that the *_alloc tests count
# with (alloc_counter.h); an OBJECT library, so that its operators are linked into every binary that uses it.
add_library(alloc_counter OBJECT alloc_counter.cpp)
target_include_directories(alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(alloc_counter PRIVATE kinhaptics::options)
