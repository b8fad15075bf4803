// Tests that the work of `run` and `check` is bounded by the size of their input, not by a number in it:
// each command below ends, accepted or refused, within 5 s of wall time (the whole process).
#include <gtest/gtest.h>

#include <string>

#include "kinhaptics/text/input_file.h"
#include "test_util.h"

namespace kinhaptics::cli {
using text::kMaxSceneFileBytes;
namespace {

std::string DefaultText() { return test::ReadFile(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml"); }

// The default scene with `key = value` put into its [simulation] table.
std::string WithSimulation(const std::string& line) {
  std::string t = DefaultText();
  const std::size_t at = t.find("[simulation]\n") + std::string("[simulation]\n").size();
  // The line replaces the table's own key of that name.
  const std::string key = line.substr(0, line.find(' '));
  const std::size_t own = t.find("\n" + key + " ", at);
  if (own != std::string::npos) t.erase(own + 1, t.find('\n', own + 1) - own);
  return t.insert(at, line + "\n");
}

// The default scene with `line` added to its first case.
std::string WithFirstCase(const std::string& line) {
  std::string t = DefaultText();
  const std::size_t at = t.find("[[case]]\n") + std::string("[[case]]\n").size();
  return t.insert(at, line + "\n");
}

test::Process RunScene(const std::string& scene_text, const std::string& args) {
  const test::TempPath scene("bounds.toml");
  test::WriteFile(scene.str(), scene_text);
  return test::RunHeadless(args + " '" + scene.str() + "'" + (args == "run" ? " --quiet" : ""), true, 5);
}

// simulation.dt = 1e-5 (the documented minimum) makes an hour's walk 3.6e8 ticks: the walk is refused with
// the bound dt sets, and so is a time-out that dt makes too long.
TEST(CliBoundsTest, TicksPerRunAreCappedWithTheBound) {
  const std::string fine = WithSimulation("dt = 1e-5");
  std::string slow_walk = fine;
  slow_walk.insert(slow_walk.find("[[case]]\n") + 9, "speed = 0.001\n");
  const test::Process walk = RunScene(slow_walk, "run");
  EXPECT_EQ(walk.exit_code, 2) << walk.out;
  EXPECT_NE(walk.out.find("at simulation.dt = 1e-05 s that is"), std::string::npos) << walk.out;
  EXPECT_NE(walk.out.find("more than the 10000000 a run may take (walk at most 100 s at this dt)"), std::string::npos)
      << walk.out;
  const test::TempPath scene("fine.toml");
  test::WriteFile(scene.str(), fine);
  const test::Process timeout = test::RunHeadless("run '" + scene.str() + "' --quiet --timeout 1000", true, 5);
  EXPECT_EQ(timeout.exit_code, 2) << timeout.out;
  EXPECT_NE(
      timeout.out.find("--timeout: 1000 s at simulation.dt = 1e-05 s is 100000000 ticks, more than the 10000000 a "
                       "run may take (a time-out of at most 100 s at this dt)"),
      std::string::npos)
      << timeout.out;
}

// A scripted hand whose parameters cannot be stepped stably at dt is refused with the stable bound (mass 1e-9
// kg made inf in the summary; stiffness 1e12 N/m and a coupler of 1e9 N/m the same).
TEST(CliBoundsTest, AnUnstableScriptedHandIsRefusedWithTheBound) {
  const struct {
    std::string scene;
    std::string says;
  } cases[] = {
      {WithFirstCase("hand = { mass = 1e-9 }"), "cannot be stepped stably at simulation.dt = 0.001 s"},
      {WithFirstCase("hand = { stiffness = 1e12 }"), "needs dt^2 (K_h + K_c + K_f) + 2 dt (B_h + B_c) < 4 m_h"},
      {WithSimulation("coupler = { stiffness = 1e9, damping = 2.0 }"), "coupler 1000000000"},
  };
  for (const auto& c : cases) {
    const test::Process p = RunScene(c.scene, "run");
    EXPECT_EQ(p.exit_code, 2) << p.out;
    EXPECT_NE(p.out.find(c.says), std::string::npos) << p.out;
    EXPECT_EQ(std::count(p.out.begin(), p.out.end(), '\n'), 1) << p.out;
  }
}

// `check` of a valid scene at the 1 MiB cap (the default cases repeated, ~3400 of them) takes one map per
// mechanism and one bottleneck tree per mode and obstacle set, then little per case: under 5 s in all.
TEST(CliBoundsTest, CheckOfAOneMebibyteSceneIsLinearInItsCases) {
  const std::string text = DefaultText();
  const std::size_t first = text.find("[[case]]");
  const std::string head = text.substr(0, first), cases = text.substr(first);
  std::string scene = head;
  int copies = 0;
  while (scene.size() + cases.size() + 64 < kMaxSceneFileBytes) {
    std::string copy = cases;
    for (std::size_t at = copy.find("name = \""); at != std::string::npos; at = copy.find("name = \"", at + 1)) {
      copy.insert(at + 8, "c" + std::to_string(copies) + "_");
    }
    scene += copy;
    ++copies;
  }
  ASSERT_GT(copies, 400);
  const test::Process p = RunScene(scene, "check");
  EXPECT_EQ(p.exit_code, 0) << p.out.substr(0, 2000);
}

}  // namespace
}  // namespace kinhaptics::cli
