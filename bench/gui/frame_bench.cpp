// gui_frame_bench [--frames N] [--paced-seconds S] [--size WxH]: frame-build time of the GUI (ImGui::NewFrame
// + App::BuildFrame + ImGui::Render: panels, draw lists, geometry, map update) while the serial arm's L1 (then
// the five-bar's L3) slider moves every frame and a scripted drag runs, with both servo loops on their 1 kHz
// threads. Prints percentiles and the servo rates as a Markdown table. No window and no OpenGL: the
// software rasterizer's time is not part of a frame build.
#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "app.h"
#include "kinhaptics/mechanisms/workspace_map.h"
#include "map_layers.h"
#include "script.h"

namespace {

using kinhaptics::gui::App;
using Clock = std::chrono::steady_clock;

struct Figures {
  std::vector<double> build_ms;
  std::vector<double> set_ms;  // the SetParameter share (validation, marking the maps dirty)
  std::array<double, 2> servo_hz{};
  // NaN until sampled: a run shorter than 1.5 s has no full second to take a minimum over (printed "nan").
  std::array<double, 2> servo_min_hz{std::nan(""), std::nan("")};
};

double Pct(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())))];
}

// One frame as the app builds it; the slider of `field` moves by a sine of the frame index.
double g_last_set_ms = 0;
double BuildOne(App& app, const std::string& field, double centre, int i, double now_s) {
  char value[32];
  std::snprintf(value, sizeof value, "%.6f", centre + 0.03 * std::sin(0.05 * i));
  const auto t0 = Clock::now();
  if (field != "none") app.SetParameter(field, value);  // what the slider does on a drag
  g_last_set_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  ImGui::NewFrame();
  app.BuildFrame(now_s);
  ImGui::Render();
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

Figures Run(App& app, const std::string& field, double centre, int frames, double paced_seconds) {
  Figures f;
  const auto start = Clock::now();
  auto now = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  ImGuiIO& io = ImGui::GetIO();
  int i = 0;
  auto sample_rates = [&] {
    const auto r = app.ServoRates();
    for (int m = 0; m < 2; ++m) {
      f.servo_hz[m] = r[m];
      if (now() > 1.5 && !(f.servo_min_hz[m] <= r[m])) f.servo_min_hz[m] = r[m];  // after the first full second
    }
  };
  if (paced_seconds > 0) {
    // 60 frames per second, like the interactive app with vsync.
    const auto period = std::chrono::microseconds(16667);
    auto next = Clock::now();
    while (now() < paced_seconds) {
      io.DeltaTime = 1.f / 60.f;
      f.build_ms.push_back(BuildOne(app, field, centre, i++, now()));
      f.set_ms.push_back(g_last_set_ms);
      sample_rates();
      next += period;
      std::this_thread::sleep_until(next);
    }
  } else {
    for (; i < frames; ++i) {
      io.DeltaTime = 1.f / 60.f;
      f.build_ms.push_back(BuildOne(app, field, centre, i, now()));
      f.set_ms.push_back(g_last_set_ms);
      sample_rates();
    }
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 3000, width = 1600, height = 900;
  double paced_seconds = 5.0;
  for (int a = 1; a + 1 < argc; a += 2) {
    if (!std::strcmp(argv[a], "--frames")) frames = std::atoi(argv[a + 1]);
    if (!std::strcmp(argv[a], "--paced-seconds")) paced_seconds = std::atof(argv[a + 1]);
    if (!std::strcmp(argv[a], "--size")) std::sscanf(argv[a + 1], "%dx%d", &width, &height);
  }
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
  unsigned char* pixels = nullptr;
  int tw = 0, th = 0;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &tw, &th);  // the atlas must exist; no backend uploads it
  ImGui::StyleColorsDark();

  kinhaptics::gui::AppOptions options;
  options.use_mouse = false;
  options.probe_stylus = false;
  options.results_path = "/dev/null";
  App app(options);
  // A drag runs all along: cursor, trajectory, hover definers and the spring are built every frame.
  app.SetScript(kinhaptics::gui::ParseScript(
      "case serial close\nwait 0.1\ncatch serial\nmove serial 0.3242 -0.1180 3\nmove serial 0.36 0.0 3\n"
      "move serial 0.1 0.2 30\n",
      "bench"));

  std::printf("# GUI frame build at %dx%d (ImGui::NewFrame + App::BuildFrame + ImGui::Render, no OpenGL)\n\n", width,
              height);
  std::printf(
      "| slider moving every frame | pacing | frames | p50 [ms] | p95 [ms] | p99 [ms] | max [ms] | "
      "servo serial / five-bar [Hz] (min over run) | of which SetParameter p50 [ms] "
      "|\n|---|---|---|---|---|---|---|---|---|\n");
  struct Case {
    const char* field;
    double centre;
  } cases[] = {{"none", 0}, {"serial.l1", 0.20}, {"fivebar.l3", 0.16}};
  for (const Case& c : cases) {
    for (int paced = 1; paced >= 0; --paced) {
      const Figures f = Run(app, c.field, c.centre, frames, paced ? paced_seconds : 0);
      // The minimum needs a run longer than 1.5 s (the rate is measured per second): "-" for shorter runs.
      char mins[48] = "-";
      if (!std::isnan(f.servo_min_hz[0]) && !std::isnan(f.servo_min_hz[1])) {
        std::snprintf(mins, sizeof mins, "%.1f / %.1f", f.servo_min_hz[0], f.servo_min_hz[1]);
      }
      std::printf("| %s | %s | %zu | %.2f | %.2f | %.2f | %.2f | %.1f / %.1f (%s) | %.3f |\n", c.field,
                  paced ? "60 Hz" : "back to back", f.build_ms.size(), Pct(f.build_ms, 0.5), Pct(f.build_ms, 0.95),
                  Pct(f.build_ms, 0.99), Pct(f.build_ms, 1.0), f.servo_hz[0], f.servo_hz[1], mins, Pct(f.set_ms, 0.5));
      std::fflush(stdout);
    }
  }
  // The share of the map recompute alone (mechanisms::MapBuilder, all modes, curves and aspects).
  std::printf("\n| map recompute alone | cells | median [ms] |\n|---|---|---|\n");
  for (int cells : {kinhaptics::gui::kMapCellsDragging, kinhaptics::gui::kMapCells}) {
    kinhaptics::mechanisms::MapBuilder builder;
    kinhaptics::mechanisms::WorkspaceMap map;
    kinhaptics::mechanisms::SerialArm arm;
    kinhaptics::mechanisms::FiveBar fb;
    std::vector<double> ts, tf;
    for (int i = 0; i < 40; ++i) {
      arm.l1 = 0.20 + 0.001 * (i % 7);
      fb.l3 = 0.16 + 0.001 * (i % 7);
      auto t0 = Clock::now();
      builder.Recompute(arm, kinhaptics::mechanisms::DefaultBox(arm), cells, cells, &map);
      auto t1 = Clock::now();
      builder.Recompute(fb, kinhaptics::mechanisms::DefaultBox(fb), cells, cells, &map);
      auto t2 = Clock::now();
      ts.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      tf.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
    }
    std::printf("| serial arm | %d x %d | %.2f |\n| five-bar | %d x %d | %.2f |\n", cells, cells, Pct(ts, 0.5), cells,
                cells, Pct(tf, 0.5));
  }
  ImGui::DestroyContext();
  return 0;
}
