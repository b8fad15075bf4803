# Benchmarks of gui/. gui_frame_bench: the time to build one frame (Dear ImGui panels and draw lists, the
# 3-D geometry, the map recompute and repaint) while a length slider moves every frame, with both servo loops
# running on their 1 kHz threads. Dear ImGui runs without a backend: no window, no OpenGL, no rasterizer.
add_executable(gui_frame_bench frame_bench.cpp)
target_include_directories(gui_frame_bench PRIVATE ${PROJECT_SOURCE_DIR}/gui/src)
target_link_libraries(gui_frame_bench PRIVATE kinhaptics::gui_core kinhaptics::options)
