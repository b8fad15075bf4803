// Tests scenes/src/compare.cpp (and cli/src/cli_compare.cpp through the headless binary): each lesson case made to
// show kinematic against dynamic behaviour shows its difference, with a margin, and `compare` prints it.
#include "kinhaptics/scenes/compare.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>

#include "figure_check.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

// A kinematic E that reaches its proxy sits on it (the inverse kinematics solved to round-off): any lag
// above this is a real separation [m].
constexpr double kNoLag = 1e-9;
// The lesson's claim for the bend: a lag a student sees on the screen and feels in the hand [m]
// (measured: 77 mm with the Touch envelope; scenes/README.md, held by lesson_figures_test.cpp).
constexpr double kVisibleLag = 5e-3;
// The stop's impact, beyond holding the push [N*m*s] (measured: 58 mN*m*s, heavy links at 2 rad/s).
constexpr double kImpactImpulse = 0.02;

Scene Lesson(const std::string& file) {
  SceneResult r = LoadScene(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/" + file);
  if (auto* e = std::get_if<ParseError>(&r)) ADD_FAILURE() << e->ToString();
  return std::get<Scene>(r);
}

CompareResult Compare(const std::string& file, const std::string& case_name) {
  RunOptions o;
  o.case_name = case_name;
  return CompareCase(Lesson(file), o);
}

TEST(CompareTest, FlickCrossesTheParallelSingularityOnlyInDynamicBehaviour) {
  const CompareResult r = Compare("lesson_fivebar_dynamic.toml", "flick");
  // Dynamic: the linkage goes through the aligned distal links, the assembly mode flips, the target is
  // reached on the far side.
  EXPECT_GE(r.dynamic.assembly_flips, 1);
  EXPECT_GE(r.dynamic.run.singularity_crossings, 1);
  EXPECT_TRUE(r.dynamic.run.reached) << r.dynamic.run.stop_reason;
  // Kinematic: the singularity is a wall; E never flips and never gets there.
  EXPECT_EQ(r.kinematic.assembly_flips, 0);
  EXPECT_EQ(r.kinematic.run.singularity_crossings, 0);
  EXPECT_FALSE(r.kinematic.run.reached);
  EXPECT_GT(r.kinematic.lag_max_m, 0.02);  // the hand goes on, the proxy separates from E at the wall
  EXPECT_GT(r.path_distance_max_m, 0.02);
}

TEST(CompareTest, HeavyLinksRoundTheBendLagOnlyInDynamicBehaviour) {
  const CompareResult r = Compare("lesson_serial_dynamic.toml", "bend");
  EXPECT_TRUE(r.kinematic.run.reached);
  EXPECT_TRUE(r.dynamic.run.reached);
  EXPECT_GE(r.dynamic.lag_max_m, kVisibleLag);
  EXPECT_LE(r.kinematic.lag_max_m, kNoLag);
  // ... and overshoots: it leaves the path its own proxy took (measured: 8.5 mm); the kinematic E stays on it.
  EXPECT_GE(r.dynamic.off_path_max_m, kVisibleLag);
  EXPECT_LE(r.kinematic.off_path_max_m, kNoLag);
  // The dynamic E swings out of the corner: its path leaves the kinematic one by more than the lag's
  // visible size, and its links carry more energy than the kinematic motion would.
  EXPECT_GE(r.path_distance_max_m, kVisibleLag);
  EXPECT_GT(r.dynamic.kinetic_energy_max_j, r.kinematic.kinetic_energy_max_j);
  EXPECT_GT(r.dynamic.joint_speed_max_rad_s, r.kinematic.joint_speed_max_rad_s);
}

TEST(CompareTest, SlamIntoTheStopHasAnImpactOnlyInDynamicBehaviour) {
  const CompareResult r = Compare("lesson_serial_dynamic.toml", "slam");
  EXPECT_GE(r.dynamic.stop_impulse_nms, kImpactImpulse);
  EXPECT_EQ(r.kinematic.stop_impulse_nms, 0.0);  // its stop only balances the push, to the last bit
  // Both reach the stop; the impact takes several times the torque of holding the push.
  EXPECT_GT(r.kinematic.stop_torque_max_nm, 0.0);
  EXPECT_GT(r.dynamic.stop_torque_max_nm, 3.0 * r.kinematic.stop_torque_max_nm);
  // The target lies past the stop: both get there only after the posture change.
  EXPECT_EQ(r.kinematic.run.mode_changes, 1);
  EXPECT_EQ(r.dynamic.run.mode_changes, 1);
  EXPECT_TRUE(r.kinematic.run.reached) << r.kinematic.run.stop_reason;
  EXPECT_TRUE(r.dynamic.run.reached) << r.dynamic.run.stop_reason;
}

TEST(CompareTest, SmoothSlowCaseBarelyDiffers) {
  // The default scene's smooth five-bar case at 5 cm/s: the two behaviours agree within millimetres, the
  // reason the lesson cases above needed speed, mass and a firm grip.
  RunOptions o;
  o.case_name = "smooth";
  o.mechanism = engine::MechanismKind::kFiveBar;
  const CompareResult r = CompareCase(DefaultScene(), o);
  EXPECT_TRUE(r.kinematic.run.reached);
  EXPECT_TRUE(r.dynamic.run.reached);
  EXPECT_LT(r.path_distance_max_m, 2e-3);
  EXPECT_EQ(r.dynamic.assembly_flips, 0);
}

TEST(CompareTest, ALongRunKeepsABoundedRecordAndItsFigures) {
  // 0.35 m at 1 mm/s: about 350 000 ticks per behaviour, more than the 2^18 samples a run keeps.
  SceneResult parsed = ParseScene(
      "[[case]]\nname='slow'\nmechanism='serial'\norigin=[0.25,0.0]\ntarget=[0.0,0.25]\n"
      "speed=0.001\ntimeout=400\n",
      "slow.toml");
  ASSERT_TRUE(std::holds_alternative<Scene>(parsed)) << std::get<ParseError>(parsed).ToString();
  RunOptions o;
  o.case_name = "slow";
  const CompareResult r = CompareCase(std::get<Scene>(parsed), o);
  ASSERT_GT(r.kinematic.run.ticks, 280000u) << r.kinematic.run.stop_reason;
  EXPECT_LE(r.kinematic.samples.size(), std::size_t{1} << 18);
  EXPECT_LE(r.dynamic.samples.size(), std::size_t{1} << 18);
  EXPECT_GT(r.kinematic.samples.size(), std::size_t{1} << 16);
  // The record stays in time order and spans the run.
  for (std::size_t i = 1; i < r.dynamic.samples.size(); ++i) {
    ASSERT_GT(r.dynamic.samples[i].time, r.dynamic.samples[i - 1].time) << i;
  }
  EXPECT_NEAR(r.kinematic.samples.back().time, r.kinematic.run.time_s, 0.01);
  EXPECT_LT(r.path_distance_max_m, 2e-3);  // slow enough that the two behaviours agree
}

TEST(CliCompareTest, PrintsTheFiguresOfBothBehaviours) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/lesson_serial_dynamic.toml";
  const test::Process p = test::RunHeadless("compare '" + scene + "' --case slam", false);
  ASSERT_EQ(p.exit_code, 0) << p.out;
  for (const char* row :
       {"kinematic", "dynamic", "time [s]", "path length [m]", "largest proxy-to-E lag [mm]",
        "largest E off the proxy's path [mm]", "largest joint speed [rad/s]", "kinetic energy peak [mJ]",
        "singularity crossings", "mode changes", "impulse at the stops", "largest distance between the E paths"}) {
    EXPECT_NE(p.out.find(row), std::string::npos) << row << " missing from:\n" << p.out;
  }
}

TEST(CliCompareTest, JsonCarriesTheSameFigures) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/lesson_fivebar_dynamic.toml";
  const test::Process p = test::RunHeadless("compare '" + scene + "' --case flick --json -", false);
  ASSERT_EQ(p.exit_code, 0) << p.out;
  const auto j = nlohmann::json::parse(p.out);
  EXPECT_EQ(j["case"], "flick");
  EXPECT_GE(j["dynamic"]["assembly_flips"].get<int>(), 1);
  EXPECT_EQ(j["kinematic"]["assembly_flips"].get<int>(), 0);
  EXPECT_GT(j["path_distance_max_m"].get<double>(), 0.02);
}

// Pixels within 8 of this 8-bit colour per channel: the lines' cores (Cairo's anti-aliasing leaves a 2-unit
// line few exact pixels); the map's reds stay more than 8 away from the dynamic line's vermilion.
int CountNear(const test::Pixels& p, int r, int g, int b) {
  int n = 0;
  for (std::size_t i = 0; i + 2 < p.rgb.size(); i += 3) {
    n += std::abs(p.rgb[i] - r) <= 8 && std::abs(p.rgb[i + 1] - g) <= 8 && std::abs(p.rgb[i + 2] - b) <= 8;
  }
  return n;
}

TEST(CliCompareTest, PlotDrawsBothBehavioursAsPngSvgAndPdf) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/lesson_serial_dynamic.toml";
  test::TempPath png("compare.png"), svg("compare.svg"), pdf("compare.pdf");
  for (const auto* out : {&png, &svg, &pdf}) {
    const test::Process p = test::RunHeadless("compare '" + scene + "' --case bend --plot '" + out->str() + "'", true);
    ASSERT_EQ(p.exit_code, 0) << p.out;
  }
  const test::Pixels p = test::LoadPng(png.str());
  ASSERT_EQ(p.width, 1200);
  EXPECT_GE(p.height, 660);  // and as much more as the legend needs
  EXPECT_LE(p.height, 760);
  // Kinematic (0, 0.45, 0.70) and dynamic (0.84, 0.37, 0) lines: paths, time series and legend.
  EXPECT_GT(CountNear(p, 0, 115, 179), 300);  // measured: 523
  EXPECT_GT(CountNear(p, 214, 94, 0), 1000);  // measured: 2369
  std::string why;
  EXPECT_TRUE(test::IsWellFormedXml(test::ReadBytes(svg.str()), &why)) << why;
  EXPECT_TRUE(test::LooksLikePdf(test::ReadBytes(pdf.str())));
  EXPECT_GT(test::RenderPdf(pdf.str(), 36).width, 0);
}

TEST(CliCompareTest, BadPlotNameIsBadInputAndAnUnwritablePlotAFailure) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/lesson_serial_dynamic.toml";
  const test::Process bad = test::RunHeadless("compare '" + scene + "' --case bend --plot out.gif", true);
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.out.find("--plot: expected a file name ending in .png, .svg or .pdf, got 'out.gif'"), std::string::npos)
      << bad.out;
  const test::Process unwritable =
      test::RunHeadless("compare '" + scene + "' --case bend --plot /nonexistent/dir/out.png", true);
  EXPECT_EQ(unwritable.exit_code, 1);
  EXPECT_EQ(std::count(unwritable.out.begin(), unwritable.out.end(), '\n'), 1) << unwritable.out;
  EXPECT_NE(unwritable.out.find("/nonexistent/dir/out.png"), std::string::npos) << unwritable.out;
}

TEST(CliCompareTest, UnknownCaseIsBadInputOnOneLine) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/lesson_serial_dynamic.toml";
  const test::Process p = test::RunHeadless("compare '" + scene + "' --case nope", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_EQ(std::count(p.out.begin(), p.out.end(), '\n'), 1) << p.out;
  EXPECT_NE(p.out.find("--case: no case named 'nope'"), std::string::npos) << p.out;
}

}  // namespace
}  // namespace kinhaptics::scenes
