# gui/: the interactive application (GLFW + OpenGL 3.3 core + Dear ImGui), a thin client of the servo loop.
# kinhaptics_gui_core: the frame builder (camera, geometry, map textures, panels, scripts); it uses Dear ImGui
#   but no OpenGL and no GLFW, so the benchmark can drive it without a window.
# kinhaptics: the executable (gui/main.cpp, the frame loop of Dear ImGui's example_glfw_opengl3) and the
#   OpenGL renderer.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(GLFW REQUIRED IMPORTED_TARGET glfw3)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)

add_library(kinhaptics_gui_core STATIC
  src/app.cpp
  src/app_input.cpp
  src/session.cpp
  src/status_json.cpp
  src/haply_gui.cpp
  src/camera.cpp
  src/compare_view.cpp
  src/draw.cpp
  src/label_layout.cpp
  src/legend_overlay.cpp
  src/map_layers.cpp
  src/mesh.cpp
  src/mode_check.cpp
  src/panels.cpp
  src/linkage_panels.cpp
  src/param_widgets.cpp
  src/plot.cpp
  src/script.cpp
  src/script_player.cpp
  src/view_text.cpp
)
add_library(kinhaptics::gui_core ALIAS kinhaptics_gui_core)
target_include_directories(kinhaptics_gui_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(kinhaptics_gui_core
  PUBLIC kinhaptics::mechanisms kinhaptics::scenes kinhaptics::evaluation kinhaptics::figures kinhaptics::text
    kinhaptics::haptics PkgConfig::IMGUI
  PRIVATE kinhaptics::options nlohmann_json::nlohmann_json)

add_executable(kinhaptics
  main.cpp
  src/gl_renderer.cpp
  src/leak_check.cpp
)
# The GLFW and OpenGL3 backends' headers sit in imgui/backends (Debian's layout).
target_include_directories(kinhaptics SYSTEM PRIVATE /usr/include/imgui/backends)
target_link_libraries(kinhaptics PRIVATE kinhaptics::gui_core kinhaptics::cli kinhaptics::options
  PkgConfig::GLFW OpenGL::GL ${CMAKE_DL_LIBS})
