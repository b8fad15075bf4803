// kinhaptics: the command line, whose `gui` verb (and no verb at all) opens this GUI. The frame loop follows
// Dear ImGui's example_glfw_opengl3/main.cpp: poll events, start the ImGui frame, build, render, swap.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_impl_glfw.h>
#include <imgui_impl_opengl3.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <thread>

#include "kinhaptics/cli/cli.h"
#include "kinhaptics/gui/gui.h"
#include "kinhaptics/haptics/exit_guard.h"
#include "kinhaptics/scenes/runner.h"
#include "kinhaptics/text/number_text.h"
#include "src/app.h"
#include "src/gl_renderer.h"
#include "src/leak_check.h"
#include "src/script.h"

namespace kinhaptics::gui {
namespace {

void GlfwErrorCallback(int error, const char* description) {
  std::fprintf(stderr, "kinhaptics: GLFW error %d: %s\n", error, description);
}

// Without a display, `kinhaptics` (no arguments) runs the default study case headless instead.
int RunHeadlessInstead(const char* why) {
  std::printf("kinhaptics: no display (%s); running the default study case headless instead\n", why);
  std::fflush(stdout);
  return scenes::RunDefaultCaseHeadless(std::cout);
}

// A test hook: $KINHAPTICS_GUI_FRAME_HZ (1 to 240) caps the graphics rate by sleeping at the end of each
// frame, standing in for a weak GPU or a busy machine (0 or unset: no cap).
double FrameCapSeconds() {
  const char* v = std::getenv("KINHAPTICS_GUI_FRAME_HZ");
  if (v == nullptr || *v == '\0') return 0;
  std::string why;
  const std::optional<double> hz = kinhaptics::text::ParseNumberText(v, &why);
  if (!hz || !(*hz >= 1 && *hz <= 240)) {
    std::fprintf(stderr, "kinhaptics: KINHAPTICS_GUI_FRAME_HZ: expected 1 to 240, got '%s'; not capped\n", v);
    return 0;
  }
  return 1.0 / *hz;
}

}  // namespace

int RunGui(const cli::GuiOptions& options) {
  // Read the script first: a bad script is a user's input error (one line, exit 2) before any window opens.
  std::vector<ScriptStep> script;
  if (!options.script.empty()) script = LoadScript(options.script);

  glfwSetErrorCallback(options.explicit_verb ? GlfwErrorCallback : nullptr);
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  const bool has_display = (display != nullptr && *display != '\0') || (wayland != nullptr && *wayland != '\0');
  if (!has_display || !glfwInit()) {
    const char* why = has_display ? "glfwInit failed" : "DISPLAY is not set";
    if (!options.explicit_verb) return RunHeadlessInstead(why);
    std::fprintf(stderr, "kinhaptics: cannot open a window: %s\n", why);
    return cli::kExitFailure;
  }

  // GL 3.3 core + GLSL 330 (the example's Linux branch asks for 3.0; the renderer's shaders need 3.3 core).
  const char* glsl_version = "#version 330 core";
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, 4);
  glfwWindowHint(GLFW_RESIZABLE, options.screenshot.empty() ? GLFW_TRUE : GLFW_FALSE);

  // Create window with graphics context
  GLFWwindow* window = glfwCreateWindow(options.width, options.height, "kinhaptics", nullptr, nullptr);
  if (window == nullptr) {
    glfwTerminate();
    if (!options.explicit_verb) return RunHeadlessInstead("no OpenGL 3.3 core context");
    std::fprintf(stderr, "kinhaptics: cannot create a window with an OpenGL 3.3 core context\n");
    return cli::kExitFailure;
  }
  glfwMakeContextCurrent(window);
  KeepGlDriverMappedForLeakCheck();  // ASan builds only: Mesa's driver stays mapped for the leak check
  glfwSwapInterval(options.screenshot.empty() ? 1 : 0);  // vsync when interactive

  // Setup Dear ImGui context
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed; write no imgui.ini into the working directory
  ImGui::StyleColorsDark();
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  // Screenshot mode: only the script moves; the X pointer left over the window neither shows in the picture
  // nor hovers a widget (no tooltip), so ImGui ignores the mouse and the pointer is hidden.
  if (!options.screenshot.empty()) {
    io.ConfigFlags |= ImGuiConfigFlags_NoMouse | ImGuiConfigFlags_NoMouseCursorChange;
    glfwSetInputMode(window, GLFW_CURSOR, GLFW_CURSOR_HIDDEN);
  }
  ImGui_ImplOpenGL3_Init(glsl_version);
  // DejaVu Sans when installed (Debian's fonts-dejavu-core), else Dear ImGui's built-in font.
  if (std::ifstream("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf").good()) {
    io.Fonts->AddFontFromFileTTF("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf", 15.0f);
  }

  int exit_code = cli::kExitOk;
  {
    GlRenderer renderer;
    if (!renderer.Init()) {
      std::fprintf(stderr, "kinhaptics: %s\n", renderer.error().c_str());
      exit_code = cli::kExitFailure;
    }
    AppOptions app_options;
    app_options.scene_path = options.scene;
    app_options.results_path = options.results;
    app_options.participant = options.participant;
    app_options.haply_port = options.haply_port;
    app_options.use_mouse = options.screenshot.empty();
    App app(app_options);
    if (!script.empty()) app.SetScript(std::move(script));
    int frames_after_script = 0;

    const double frame_cap_s = FrameCapSeconds();
    // Main loop. SIGINT / SIGTERM: the devices are zeroed at once (exit_guard.h); the loop then ends and the
    // app closes them, within the guard's grace time.
    haptics::InstallStopSignals(3.0);
    while (exit_code == cli::kExitOk && !glfwWindowShouldClose(window) && haptics::StopSignal() == 0) {
      const double frame_start_s = glfwGetTime();
      glfwPollEvents();

      // Start the Dear ImGui frame
      ImGui_ImplOpenGL3_NewFrame();
      ImGui_ImplGlfw_NewFrame();
      ImGui::NewFrame();

      app.BuildFrame(glfwGetTime());

      // Rendering
      ImGui::Render();
      int display_w = 0, display_h = 0;
      glfwGetFramebufferSize(window, &display_w, &display_h);
      renderer.Draw(app.frame(), display_w, display_h);
      ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());

      if (!options.screenshot.empty() && app.ScriptDone() && ++frames_after_script >= options.frames) {
        if (auto e = SaveBackBufferPng(options.screenshot, display_w, display_h)) {
          std::fprintf(stderr, "kinhaptics: %s\n", e->c_str());
          exit_code = cli::kExitFailure;
        }
        // The status, and the pointer mode the window really has (the app only asks ImGui for it).
        nlohmann::json status = nlohmann::json::parse(app.StatusJson());
        status["system_pointer"] = glfwGetInputMode(window, GLFW_CURSOR) == GLFW_CURSOR_HIDDEN ? "hidden" : "normal";
        std::ofstream(options.screenshot + ".json") << status.dump() << "\n";
        for (const std::string& e : app.VisibleErrors()) std::fprintf(stderr, "kinhaptics: shown: %s\n", e.c_str());
        break;
      }
      glfwSwapBuffers(window);
      if (frame_cap_s > 0) {
        const double left = frame_start_s + frame_cap_s - glfwGetTime();
        if (left > 0) std::this_thread::sleep_for(std::chrono::duration<double>(left));
      }
    }
    renderer.Shutdown();
  }

  // Cleanup
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();

  glfwDestroyWindow(window);
  glfwTerminate();
  if (const int sig = haptics::StopSignal(); sig != 0) return 128 + sig;
  return exit_code;
}

}  // namespace kinhaptics::gui

int main(int argc, char** argv) { return kinhaptics::cli::RunCli(argc, argv, &kinhaptics::gui::RunGui); }
