// Checks the screenshot of a scene at the smallest accepted step (simulation.dt = 1e-5 s, dynamic): the GUI
// drew every frame asked for (ctest's time-out bounds the time), each servo loop ran its ticks, and a loop
// that fell behind real time says so on screen in a banner naming its factor and dt.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

using nlohmann::json;

json Status(const std::string& name) {
  const char* dir = std::getenv("KINHAPTICS_GUI_SHOTS");
  const std::string path = std::string(dir != nullptr ? dir : ".") + "/" + name + ".png.json";
  std::ifstream f(path);
  json j;
  if (!f) {
    ADD_FAILURE() << "cannot read " << path;
    return j;
  }
  f >> j;
  return j;
}

TEST(RealTime, TheGuiDrawsEveryFrameAtTheSmallestStepAndSaysWhenItIsBehind) {
  const json s = Status("dt_1e-5");
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s["frames"].get<int>(), 12);
  int behind = 0;
  for (const char* m : {"serial", "fivebar"}) {
    const json& mech = s["mechanisms"][m];
    EXPECT_GT(mech["servo_ticks"].get<long>(), 100) << m;
    const double factor = mech["servo_realtime_factor"].get<double>();
    EXPECT_GT(factor, 0.0) << m;
    EXPECT_LT(factor, 1.05) << m;
    if (!mech["servo_behind"].get<bool>()) continue;
    ++behind;
    EXPECT_GT(mech["servo_ticks_cut"].get<long>(), 0) << m;
    const std::string prefix = std::string(m) == "serial" ? "serial arm: " : "five-bar: ";
    bool said = false;
    for (const json& b : s["banners"]) {
      const std::string text = b["text"].get<std::string>();
      said = said || (text.rfind(prefix + "simulation running at ", 0) == 0 &&
                      text.find("x real time: dt = 1e-05 s too small for this machine") != std::string::npos);
    }
    EXPECT_TRUE(said) << m << ": behind real time and not said; banners " << s["banners"].dump();
  }
  // The dynamic linkages' ticks at 1e-5 s cost far more than the 10 us of simulated time each: on this
  // machine class (2 cores, software GL) at least one loop is behind. Say so if a machine keeps up.
  if (behind == 0) GTEST_SKIP() << "both loops kept real time at dt = 1e-5 s: nothing to say on screen";
}

}  // namespace
