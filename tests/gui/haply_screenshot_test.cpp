// Checks the GUI run with the stand-in Haply board (made by ctest: gui_haply_shot runs `kinhaptics gui
// --haply PORT` under xvfb-run): the Haply found and driving the five-bar on the fitted mapping, and the
// friction felt on the way through the parallel singularity: the handle lags the scripted hand where the
// five-bar's definer is low, and keeps up with it where the definer is high. The board's trace is the
// evidence for the lag; the PNG and its status JSON for what the screen shows.
#include <gtest/gtest.h>
#include <stb_image.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/friction.h"

namespace {

using nlohmann::json;

std::string ShotPath(const std::string& file) {
  const char* dir = std::getenv("KINHAPTICS_GUI_SHOTS");
  return std::string(dir != nullptr ? dir : ".") + "/" + file;
}

json LoadJson(const std::string& file) {
  std::ifstream f(ShotPath(file));
  json j;
  if (!f) {
    ADD_FAILURE() << "cannot read " << ShotPath(file);
    return j;
  }
  f >> j;
  return j;
}

TEST(HaplyDrag, FoundDrivingTheFiveBarOnTheFittedMapping) {
  const json st = LoadJson("haply.png.json");
  const json tr = LoadJson("haply_trace.json");
  ASSERT_TRUE(st.contains("stylus"));
  const json& s = st["stylus"];
  ASSERT_TRUE(s["found"].get<bool>()) << s.dump();
  EXPECT_NE(s["status"].get<std::string>().find("Haply"), std::string::npos) << s.dump();
  EXPECT_EQ(s["side"].get<std::string>(), "fivebar");
  EXPECT_EQ(s["kind"].get<std::string>(), "haply");
  EXPECT_EQ(s["loop_device"].get<std::string>(), "haply");  // a device kind of its own, not "stylus"
  // The GUI fitted the mapping the hand's path was planned with.
  EXPECT_NEAR(s["scale"].get<double>(), tr["mapping"]["scale"].get<double>(), 1e-9);
  EXPECT_NEAR(s["offset_W"][0].get<double>(), tr["mapping"]["offset_W"][0].get<double>(), 1e-9);
  EXPECT_NEAR(s["offset_W"][1].get<double>(), tr["mapping"]["offset_W"][1].get<double>(), 1e-9);
  EXPECT_TRUE(tr["setup_ok"].get<bool>()) << tr["protocol_error"];
  EXPECT_TRUE(st["errors"].empty()) << st["errors"].dump();
  EXPECT_GT(tr["torque_packets"].get<long>(), 2000) << "the board was hardly exchanged with";
}

// Along the drag, the five-bar's definer at the handle's scene point (the default five-bar in its scene
// modes, the composed rendering of the default scene); the lag |hand - handle| in the device [m].
TEST(HaplyDrag, HandleLagsTheHandWhereTheDefinerIsLow) {
  const json tr = LoadJson("haply_trace.json");
  ASSERT_TRUE(tr.contains("samples"));
  const double scale = tr["mapping"]["scale"].get<double>();
  const Eigen::Vector2d offset(tr["mapping"]["offset_W"][0].get<double>(), tr["mapping"]["offset_W"][1].get<double>());
  const kinhaptics::mechanisms::FiveBar fb;
  double lag_low = 0, lag_high = 0, force_low = 0, force_high = 0;
  int n_low = 0, n_high = 0;
  for (const auto& s : tr["samples"]) {
    const double t = s[0].get<double>();
    if (t < 2.6 || t > 9.5) continue;  // the hand moving down
    const Eigen::Vector2d hand(s[1].get<double>(), s[2].get<double>()), handle(s[3].get<double>(), s[4].get<double>());
    const Eigen::Vector2d tau(s[5].get<double>(), s[6].get<double>());
    const Eigen::Vector2d p_W = offset + scale * (-handle);  // D = -P
    const auto c = kinhaptics::mechanisms::SolveInverse(fb, p_W, {-1, 1});
    if (!c) continue;
    const double d = kinhaptics::mechanisms::ComputeDefiners(fb, *c).composed;
    const double lag = (hand - handle).norm();
    if (d < 0.15) {
      lag_low += lag;
      force_low += tau.norm();
      ++n_low;
    } else if (d > 0.5) {
      lag_high += lag;
      force_high += tau.norm();
      ++n_high;
    }
  }
  ASSERT_GE(n_low, 20) << "the drag hardly reached the singular region";
  ASSERT_GE(n_high, 20) << "the drag hardly passed the safe region";
  lag_low /= n_low;
  lag_high /= n_high;
  force_low /= n_low;
  force_high /= n_high;
  RecordProperty("lag_low_mm", std::to_string(lag_low * 1e3));
  RecordProperty("lag_high_mm", std::to_string(lag_high * 1e3));
  std::printf(
      "mean lag %.2f mm where the definer < 0.15 (%d samples), %.2f mm where > 0.5 (%d); mean |tau| "
      "%.4f and %.4f N*m\n",
      lag_low * 1e3, n_low, lag_high * 1e3, n_high, force_low, force_high);
  EXPECT_GT(lag_low, 2.0 * lag_high);
  EXPECT_GT(force_low, force_high);
}

TEST(HaplyDrag, ScreenshotShowsTheFiveBarCursorInTheDangerColour) {
  const json st = LoadJson("haply.png.json");
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(ShotPath("haply.png").c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 1600);
  EXPECT_EQ(h, 900);
  const json& c = st["cursor"];
  EXPECT_EQ(c["mechanism"].get<std::string>(), "fivebar");
  EXPECT_LT(c["definer"].get<double>(), 0.3) << "E is not held near the singularity at the screenshot";
  const int x = static_cast<int>(c["px"][0].get<double>()), y = static_cast<int>(c["px"][1].get<double>());
  ASSERT_TRUE(x >= 0 && y >= 0 && x < w && y < h);
  const unsigned char* p = px + (static_cast<std::size_t>(y) * w + x) * 3;
  EXPECT_GT(p[0], p[1] + 60) << "the cursor is not red on screen: " << int(p[0]) << "," << int(p[1]) << ","
                             << int(p[2]);
  stbi_image_free(px);
}

// The board stalled mid-drag: zero torque was the last thing it got, the five-bar is back on the mouse and the
// reason is in the banner (the status file's errors are the ones on screen).
TEST(HaplyStall, ZeroTorqueFellBackToTheMouseWithTheReasonOnScreen) {
  const json st = LoadJson("haply_stall.png.json");
  const json tr = LoadJson("haply_stall_trace.json");
  ASSERT_TRUE(tr["faulted"].get<bool>()) << "the board never stalled (the run ended first)";
  EXPECT_GE(tr["torque_packets_since_fault"].get<long>(), 1);
  EXPECT_EQ(tr["tau_last_since_fault"][0].get<double>(), 0.0);
  EXPECT_EQ(tr["tau_last_since_fault"][1].get<double>(), 0.0);
  ASSERT_TRUE(st.contains("stylus"));
  EXPECT_EQ(st["stylus"]["loop_device"].get<std::string>(), "mouse");
  bool said = false;
  for (const auto& e : st["errors"]) {
    // The banner names the device by its own kind: "haply board stopped answering" (or "haply: ...").
    const std::string text = e.get<std::string>();
    said =
        said || (text.find("board stopped answering") != std::string::npos && text.find("haply") != std::string::npos);
  }
  EXPECT_TRUE(said) << st["errors"].dump();
}

// SIGTERM mid-drag (a force on the handle): the last torque the board got is zero, and the GUI ended.
TEST(HaplySigterm, TheLastTorqueWrittenIsZero) {
  const json tr = LoadJson("haply_sigterm_trace.json");
  ASSERT_TRUE(tr["signalled"].get<bool>()) << "the run ended before the signal";
  EXPECT_GT(tr["tau_at_signal"].get<double>(), 0.0) << "no torque on the handle when the signal came";
  EXPECT_GE(tr["torque_packets_after_signal"].get<long>(), 1);
  EXPECT_EQ(tr["tau_last"][0].get<double>(), 0.0);
  EXPECT_EQ(tr["tau_last"][1].get<double>(), 0.0);
  EXPECT_EQ(tr["exit_status"].get<int>(), 128 + 15) << "the GUI did not end by its own frame loop";
}

}  // namespace
