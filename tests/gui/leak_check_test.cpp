// Tests gui/src/leak_check.cpp in the ASan build: a program that opens a GL window as the app does. Run as
// is, LeakSanitizer must stay quiet about Mesa's driver (gui_lsan_mesa_quiet); run with `leak`, it loses
// 112 bytes of its own, which LeakSanitizer must still report (gui_lsan_reports_our_leak).
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstdio>
#include <cstring>

#include "leak_check.h"

namespace {
int* volatile lost = nullptr;  // volatile: the allocation below is not optimized away
}  // namespace

int main(int argc, char** argv) {
  if (glfwInit() == 0) return 3;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SAMPLES, 4);
  GLFWwindow* window = glfwCreateWindow(320, 240, "leak check", nullptr, nullptr);
  if (window == nullptr) {
    glfwTerminate();
    return 4;
  }
  glfwMakeContextCurrent(window);
  kinhaptics::gui::KeepGlDriverMappedForLeakCheck();
  glfwSwapBuffers(window);
  if (argc > 1 && std::strcmp(argv[1], "leak") == 0) {
    lost = new int[28];  // 112 bytes, the size of the Mesa leak this guards against
    lost = nullptr;
  }
  glfwDestroyWindow(window);
  glfwTerminate();
  std::puts("window opened and closed");
  return 0;
}
