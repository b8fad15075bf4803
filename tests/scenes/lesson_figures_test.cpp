// Tests that the figures the documents state about the lessons come from the program: each figure of the
// compare table in scenes/README.md (and the stops the lesson texts name) is read out of the document's own
// text and checked against what `compare` and the runner measure, within a two-sided bound, so that a
// change that moves a figure, or an edit of the text, fails here until the two agree again.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <string>
#include <variant>

#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/scenes/compare.h"
#include "kinhaptics/scenes/runner.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

// A measured figure may differ from the one stated by this share, either way [-].
constexpr double kBound = 0.20;

std::string Readme() { return test::ReadFile(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/README.md"); }

Scene Lesson(const std::string& file) {
  SceneResult r = LoadScene(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/" + file);
  if (auto* e = std::get_if<ParseError>(&r)) ADD_FAILURE() << e->ToString();
  return std::get<Scene>(r);
}

// The table row of the compare lessons for `case_name` ("| `FILE`, `CASE` | ... |").
std::string Row(const std::string& text, const std::string& file, const std::string& case_name) {
  const std::string key = "| `" + file + "`, `" + case_name + "` |";
  const std::size_t at = text.find(key);
  if (at == std::string::npos) {
    ADD_FAILURE() << "scenes/README.md has no row " << key;
    return {};
  }
  return text.substr(at, text.find('\n', at) - at);
}

// The number the row states where `pattern` (a regex with one number group) matches; NaN when it does not.
double Stated(const std::string& row, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(row, m, std::regex(pattern))) {
    ADD_FAILURE() << "the row does not state /" << pattern << "/: " << row;
    return std::nan("");
  }
  return std::stod(m[1].str());
}

void ExpectWithin(double measured, double stated, const std::string& what) {
  EXPECT_GE(measured, (1.0 - kBound) * stated) << what << ": stated " << stated << ", measured " << measured;
  EXPECT_LE(measured, (1.0 + kBound) * stated) << what << ": stated " << stated << ", measured " << measured;
}

// The hand's largest speed in one behaviour's run [m/s]: the stylus (proxy) speed.
double HandSpeedMax(const Scene& scene, const std::string& case_name, engine::Behaviour b) {
  RunOptions o;
  o.case_name = case_name;
  o.behaviour = b;
  double v = 0;
  o.on_tick = [&](const haptics::Snapshot& s) { v = std::max(v, s.v_WProxy.norm()); };
  RunCase(scene, o);
  return v;
}

CompareResult Compare(const Scene& scene, const std::string& case_name) {
  RunOptions o;
  o.case_name = case_name;
  return CompareCase(scene, o);
}

TEST(LessonFiguresTest, TheFlickRowStatesWhatCompareMeasures) {
  const std::string row = Row(Readme(), "lesson_fivebar_dynamic.toml", "flick");
  const Scene scene = Lesson("lesson_fivebar_dynamic.toml");
  const CompareResult r = Compare(scene, "flick");
  const double v = std::max(HandSpeedMax(scene, "flick", engine::Behaviour::kDynamic),
                            HandSpeedMax(scene, "flick", engine::Behaviour::kKinematic));
  std::printf("flick: hand %.3f m/s, kinematic lag %.2f mm, flips %d / %d\n", v, 1e3 * r.kinematic.lag_max_m,
              r.dynamic.assembly_flips, r.kinematic.assembly_flips);
  ExpectWithin(v, Stated(row, R"(reaches ([0-9.]+) m/s)"), "flick hand speed");
  ExpectWithin(1e3 * r.kinematic.lag_max_m, Stated(row, R"(the proxy ([0-9.]+) mm past E)"), "flick kinematic lag");
  EXPECT_EQ(r.dynamic.assembly_flips, static_cast<int>(Stated(row, R"(assembly mode flips \(([0-9]+)\))")));
  EXPECT_EQ(r.kinematic.assembly_flips, static_cast<int>(Stated(row, R"(\(([0-9]+) flips\))")));
  EXPECT_TRUE(r.dynamic.run.reached);
  EXPECT_FALSE(r.kinematic.run.reached);
}

TEST(LessonFiguresTest, TheBendRowStatesWhatCompareMeasures) {
  const std::string row = Row(Readme(), "lesson_serial_dynamic.toml", "bend");
  const Scene scene = Lesson("lesson_serial_dynamic.toml");
  const CompareResult r = Compare(scene, "bend");
  const double v = std::max(HandSpeedMax(scene, "bend", engine::Behaviour::kDynamic),
                            HandSpeedMax(scene, "bend", engine::Behaviour::kKinematic));
  std::printf("bend: hand %.3f m/s, lag %.2f mm, off path %.2f mm, paths %.2f mm apart\n", v, 1e3 * r.dynamic.lag_max_m,
              1e3 * r.dynamic.off_path_max_m, 1e3 * r.path_distance_max_m);
  ExpectWithin(v, Stated(row, R"(reaching ([0-9.]+) m/s)"), "bend hand speed");
  ExpectWithin(1e3 * r.dynamic.lag_max_m, Stated(row, R"(lags the proxy by up to ([0-9.]+) mm)"), "bend lag");
  ExpectWithin(1e3 * r.dynamic.off_path_max_m, Stated(row, R"(swings ([0-9.]+) mm off)"), "bend off path");
  ExpectWithin(1e3 * r.path_distance_max_m, Stated(row, R"(paths ([0-9.]+) mm apart)"), "bend paths apart");
  EXPECT_EQ(r.kinematic.lag_max_m, 0.0);
  EXPECT_EQ(r.kinematic.off_path_max_m, 0.0);
}

TEST(LessonFiguresTest, TheSlamRowStatesWhatCompareMeasures) {
  const std::string row = Row(Readme(), "lesson_serial_dynamic.toml", "slam");
  const Scene scene = Lesson("lesson_serial_dynamic.toml");
  const CompareResult r = Compare(scene, "slam");
  const double v = std::max(HandSpeedMax(scene, "slam", engine::Behaviour::kDynamic),
                            HandSpeedMax(scene, "slam", engine::Behaviour::kKinematic));
  std::printf("slam: hand %.3f m/s, impulse %.1f mN*m*s, torque %.2f / %.3f N*m\n", v, 1e3 * r.dynamic.stop_impulse_nms,
              r.dynamic.stop_torque_max_nm, r.kinematic.stop_torque_max_nm);
  ExpectWithin(v, Stated(row, R"(reaching ([0-9.]+) m/s)"), "slam hand speed");
  ExpectWithin(1e3 * r.dynamic.stop_impulse_nms, Stated(row, R"(impulse of ([0-9.]+) mN\*m\*s)"), "slam impulse");
  ExpectWithin(r.dynamic.stop_torque_max_nm, Stated(row, R"(up to ([0-9.]+) N\*m)"), "slam dynamic torque");
  ExpectWithin(r.kinematic.stop_torque_max_nm, Stated(row, R"(impulse 0, ([0-9.]+) N\*m to hold)"),
               "slam kinematic torque");
  EXPECT_EQ(r.kinematic.stop_impulse_nms, 0.0);
}

// The stops the lesson texts name are the scene's: "joint 1 stops at -90 deg", "Joint 1 stops at -60 and
// +150 deg", within half a degree.
TEST(LessonFiguresTest, TheStopsTheLessonTextsNameAreTheScenes) {
  const auto deg = [](double rad) { return rad * 180.0 / mechanisms::kPi; };
  int checked = 0;
  for (const std::string& file : test::ShippedScenes()) {
    const Scene scene = Lesson(file.substr(file.find_last_of('/') + 1));
    const auto& limit = std::get<mechanisms::SerialArm>(scene.serial.params.linkage).limits[0];
    std::vector<std::string> texts{scene.text};
    for (const StudyCase& c : scene.cases) texts.push_back(c.text);
    for (const std::string& t : texts) {
      std::smatch m;
      if (std::regex_search(t, m, std::regex(R"([Jj]oint 1 stops at (-?[0-9.]+) and \+?([0-9.]+) deg)"))) {
        ASSERT_TRUE(limit.enabled) << file;
        EXPECT_NEAR(std::stod(m[1].str()), deg(limit.min), 0.5) << file << ": " << t;
        EXPECT_NEAR(std::stod(m[2].str()), deg(limit.max), 0.5) << file << ": " << t;
        ++checked;
      } else if (std::regex_search(t, m, std::regex(R"([Jj]oint 1 stops at (-?[0-9.]+) deg)"))) {
        ASSERT_TRUE(limit.enabled) << file;
        const double d = std::stod(m[1].str());
        EXPECT_NEAR(d, d < 0 ? deg(limit.min) : deg(limit.max), 0.5) << file << ": " << t;
        ++checked;
      }
    }
  }
  EXPECT_GE(checked, 2);
}

}  // namespace
}  // namespace kinhaptics::scenes
