// Tests figures/trajectory_plot.h (the paper's Figs. 12 and 13) and `kinhaptics plot trajectory` end to end:
// in the default scene's mode_change cases no point of E's path lies on a pixel drawn as unreachable for the
// mode E is in there (while the start mode's map would put the serial path on grey); the mode change and the
// crossings found; a trace read back gives the run's panels; every format valid; bad input exit 2.
#include "kinhaptics/figures/trajectory_plot.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "figure_check.h"
#include "kinhaptics/figures/compare_plot.h"
#include "kinhaptics/figures/map_image.h"
#include "kinhaptics/figures/palette.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/scenes/compare.h"
#include "kinhaptics/scenes/runner.h"
#include "test_util.h"

namespace kinhaptics::figures {
using scenes::CompareCase;
using scenes::CompareResult;
using scenes::DefaultScene;
using scenes::RunOptions;
using scenes::RunSummary;
using scenes::Scene;
using scenes::StudyCase;
using scenes::TraceHeader;
namespace {

namespace mech = kinhaptics::mechanisms;

bool IsUnreachable(const test::Pixels& p, int x, int y) {
  const test::Pixels::Px c = p.At(x, y);
  return c.r == ColorByte(kUnreachableColor.r) && c.g == ColorByte(kUnreachableColor.g) &&
         c.b == ColorByte(kUnreachableColor.b);
}

struct CaseRun {
  Scene scene;
  const StudyCase* study_case = nullptr;
  TrajectoryPath path;
  RunSummary summary;
};

CaseRun RunDefault(engine::MechanismKind kind, const std::string& case_name, bool mode_change = true) {
  CaseRun r;
  r.scene = DefaultScene();
  r.study_case = r.scene.FindCase(case_name, kind);
  RunOptions o;
  o.case_name = case_name;
  o.mechanism = kind;
  o.apply_mode_change = mode_change;
  r.path = RunTrajectory(r.scene, o, &r.summary);
  r.path.label = "E";
  r.path.style = LineStyle{kInk, 2, 0, 0, kPaper};
  return r;
}

class TrajectoryModeChangeTest : public ::testing::TestWithParam<engine::MechanismKind> {};

// The ground under the path (the figure drawn without it, the same layout): every sample's pixel, in the
// panel of the mode E was in, is a map cell of that mode that it reaches; the serial path after its posture
// change would lie on grey in the start posture's panel (what `compare --plot` drew before).
TEST_P(TrajectoryModeChangeTest, NoPathPointLiesOnAPixelDrawnUnreachableForItsMode) {
  const engine::MechanismKind kind = GetParam();
  const CaseRun run = RunDefault(kind, "mode_change");
  ASSERT_TRUE(run.summary.reached) << run.summary.stop_reason;
  ASSERT_GT(run.path.samples.size(), 100u);
  TrajectoryFigureOptions opt;
  opt.title = "t";
  opt.cells = 300;
  opt.scene.study_case = run.study_case;
  opt.scene.draw_paths = false;
  test::TempPath png("trajectory_ground.png");
  TrajectoryFigureLayout layout;
  ASSERT_FALSE(WriteTrajectoryFigure(run.scene.Setup(kind).params, {run.path}, opt, png.str(), &layout).has_value());
  ASSERT_EQ(layout.panels.size(), 2u);  // the start mode and the mode changed to
  EXPECT_EQ(layout.panels[0].mode, mech::ModeIndex(kind, run.study_case->start_mode));
  EXPECT_EQ(layout.panels[1].mode, mech::ModeIndex(kind, run.study_case->mode_change->mode));
  const test::Pixels p = test::LoadPng(png.str());
  ASSERT_EQ(p.width, static_cast<int>(layout.width));
  int checked = 0, grey_in_start_panel = 0;
  for (const TrajectorySample& s : run.path.samples) {
    const int mode = mech::ModeIndex(kind, s.mode);
    for (const TrajectoryPanel& panel : layout.panels) {
      const int x = static_cast<int>(std::floor(panel.axes.X(s.p_WE.x())));
      const int y = static_cast<int>(std::floor(panel.axes.Y(s.p_WE.y())));
      ASSERT_TRUE(x >= panel.axes.area.x && x < panel.axes.area.x + panel.axes.area.w) << x;
      ASSERT_TRUE(y >= panel.axes.area.y && y < panel.axes.area.y + panel.axes.area.h) << y;
      if (panel.mode == mode) {
        EXPECT_FALSE(IsUnreachable(p, x, y)) << "t " << s.time << " at " << s.p_WE.transpose() << " in mode " << mode;
        ++checked;
      } else if (&panel == &layout.panels[0]) {
        grey_in_start_panel += IsUnreachable(p, x, y);
      }
    }
  }
  EXPECT_EQ(checked, static_cast<int>(run.path.samples.size()));
  if (kind == engine::MechanismKind::kSerial) {
    EXPECT_GT(grey_in_start_panel, 100);
  }
}

// The runner's one commanded change is found as a jump of the joints, at the origin (after_waypoint = 0).
TEST_P(TrajectoryModeChangeTest, TheCommandedChangeIsFoundAtTheOrigin) {
  const engine::MechanismKind kind = GetParam();
  const CaseRun run = RunDefault(kind, "mode_change");
  const std::vector<TrajectoryEvent> ev = FindTrajectoryEvents(kind, run.path);
  int changes = 0, crossings = 0;
  for (const TrajectoryEvent& e : ev) {
    if (e.kind == TrajectoryEvent::Kind::kModeChange) {
      ++changes;
      EXPECT_LT((e.p_W - run.study_case->p_WOrigin).norm(), run.study_case->catch_radius + 1e-3);
    } else {
      ++crossings;
    }
  }
  EXPECT_EQ(changes, run.summary.mode_changes);
  EXPECT_EQ(changes, 1);
  EXPECT_EQ(crossings, run.summary.singularity_crossings);
}

// Without its mode change the case is held short of the target: the figure marks where, in the start mode.
TEST_P(TrajectoryModeChangeTest, WithoutTheChangeThePathIsHeldInTheStartMode) {
  const engine::MechanismKind kind = GetParam();
  const CaseRun run = RunDefault(kind, "mode_change", false);
  EXPECT_FALSE(run.summary.reached);
  EXPECT_EQ(run.path.held_reason, run.summary.stop_reason);
  EXPECT_EQ(TrajectoryPanelModes(kind, {run.path}),
            std::vector<int>{mech::ModeIndex(kind, run.study_case->start_mode)});
}

INSTANTIATE_TEST_SUITE_P(BothMechanisms, TrajectoryModeChangeTest,
                         ::testing::Values(engine::MechanismKind::kSerial, engine::MechanismKind::kFiveBar));

// A `run --trace` CSV read back: the same points, modes and events as the run it came from.
TEST(TrajectoryTraceTest, ATraceReadBackGivesTheRunsPanelsAndEvents) {
  const Scene scene = DefaultScene();
  std::ostringstream trace;
  RunOptions o;
  o.case_name = "mode_change";
  o.mechanism = engine::MechanismKind::kFiveBar;
  o.trace = &trace;
  RunSummary s;
  const TrajectoryPath run = RunTrajectory(scene, o, &s);
  TrajectoryPath read;
  ASSERT_FALSE(ReadTrajectoryTrace(trace.str(), &read).has_value());
  EXPECT_GE(read.samples.size(), run.samples.size());  // the trace has the ticks before the catch too
  EXPECT_EQ(TrajectoryPanelModes(mech::MechanismKind::kFiveBar, {read}),
            TrajectoryPanelModes(mech::MechanismKind::kFiveBar, {run}));
  EXPECT_EQ(FindTrajectoryEvents(mech::MechanismKind::kFiveBar, read).size(),
            FindTrajectoryEvents(mech::MechanismKind::kFiveBar, run).size());
  EXPECT_NEAR((read.samples.back().p_WE - run.samples.back().p_WE).norm(), 0, 1e-6);
}

TEST(TrajectoryTraceTest, BadTracesNameTheLineAndTheColumn) {
  TrajectoryPath p;
  auto e = ReadTrajectoryTrace("time_s,e_x,e_y\n0,0,0\n", &p);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("theta1"), std::string::npos) << *e;
  const std::string header = TraceHeader() + "\n";
  std::string row = "0,1";
  for (int i = 0; i < 26; ++i) row += ",0.5";
  e = ReadTrajectoryTrace(header + row + "\n", &p);  // posture 0.5: not a sign
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->rfind("2: ", 0), 0u) << *e;
  e = ReadTrajectoryTrace(header + "0,1,x\n", &p);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("'x'"), std::string::npos) << *e;
  EXPECT_TRUE(ReadTrajectoryTrace(header, &p).has_value());  // no rows
  EXPECT_TRUE(ReadTrajectoryTrace("", &p).has_value());
}

// A case's figure drawn from a trace shows the trace, not a run of the case: a trace held in posture -1 gives
// that posture's panel alone (the case's own run starts in +1 and visits both) and one run from the trace.
TEST(CaseTrajectoryFigureTest, ATraceIsDrawnInsteadOfTheCasesRun) {
  const Scene scene = DefaultScene();
  CaseTrajectoryPlot plot;
  plot.scene = &scene;
  plot.study_case = scene.FindCase("mode_change", engine::MechanismKind::kSerial);
  ASSERT_NE(plot.study_case, nullptr);
  plot.cells = 64;
  TrajectoryPath trace;
  for (int k = 0; k < 3; ++k) {
    TrajectorySample s;
    s.time = 0.01 * k;
    s.p_WE = {0.2, 0.05 + 0.01 * k};
    s.mode.posture = -1;
    s.q = {0.3, -1.0, 0, 0};
    trace.samples.push_back(s);
  }
  plot.trace = trace;
  test::TempPath png("case_from_trace.png");
  CaseTrajectoryFigure figure;
  ASSERT_FALSE(WriteCaseTrajectoryFigure(plot, png.str(), &figure).has_value());
  ASSERT_EQ(figure.runs.size(), 1u);
  EXPECT_TRUE(figure.runs[0].from_trace);
  EXPECT_EQ(figure.runs[0].samples, 3u);
  ASSERT_EQ(figure.layout.panels.size(), 1u);
  EXPECT_EQ(figure.layout.panels[0].mode, 1);  // posture -1
  EXPECT_GT(test::LoadPng(png.str()).width, 0);
}

class PlotTrajectoryVerbTest : public ::testing::Test {
 protected:
  static std::string Scene() { return std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml"; }
};

TEST_F(PlotTrajectoryVerbTest, BothMechanismsWriteValidPngSvgAndPdf) {
  for (const char* mech_name : {"serial", "fivebar"}) {
    for (const char* ext : {"png", "svg", "pdf"}) {
      test::TempPath out(std::string("traj_") + mech_name + "." + ext);
      const test::Process p = test::RunHeadless("plot trajectory '" + Scene() + "' --case mode_change --mechanism " +
                                                    mech_name + " --without-mode-change --out '" + out.str() + "'",
                                                false);
      ASSERT_EQ(p.exit_code, 0) << mech_name << " " << ext;
      const nlohmann::json j = nlohmann::json::parse(p.out);
      EXPECT_EQ(j["panel_modes"].size(), 2u) << p.out;
      EXPECT_EQ(j["runs"].size(), 2u);
      EXPECT_TRUE(j["runs"][0]["reached"].get<bool>());
      EXPECT_FALSE(j["runs"][1]["reached"].get<bool>());
      const std::string bytes = test::ReadBytes(out.str());
      if (std::string(ext) == "png") {
        EXPECT_GT(test::LoadPng(out.str()).width, 0);
      } else if (std::string(ext) == "svg") {
        std::string why;
        EXPECT_TRUE(test::IsWellFormedXml(bytes, &why)) << why;
      } else {
        EXPECT_TRUE(test::LooksLikePdf(bytes));
        EXPECT_GT(test::RenderPdf(out.str(), 36).width, 0);
      }
    }
  }
}

TEST_F(PlotTrajectoryVerbTest, ATraceFileIsDrawnAndBadInputExitsTwo) {
  test::TempPath trace("traj_trace.csv"), out("traj_from_trace.png");
  ASSERT_EQ(test::RunHeadless("run '" + Scene() +
                                  "' --case mode_change --mechanism serial --quiet --trace-every 5 --trace '" +
                                  trace.str() + "'",
                              false)
                .exit_code,
            0);
  const test::Process p =
      test::RunHeadless("plot trajectory '" + Scene() + "' --case mode_change --mechanism serial --trace '" +
                            trace.str() + "' --out '" + out.str() + "'",
                        false);
  ASSERT_EQ(p.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(p.out)["panel_modes"], nlohmann::json::parse("[0, 1]"));
  const std::vector<std::string> bad_args{
      "--case nosuch --out x.png", "--case mode_change --out x.gif", "--case mode_change --size 10 --out x.png",
      "--case mode_change --trace /nonexistent.csv --out x.png",
      "--case mode_change --trace '" + std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml' --out x.png"};
  for (const std::string& args : bad_args) {
    const test::Process bad = test::RunHeadless("plot trajectory '" + Scene() + "' " + args, true);
    EXPECT_EQ(bad.exit_code, 2) << args << ": " << bad.out;
    EXPECT_EQ(std::count(bad.out.begin(), bad.out.end(), '\n'), 1) << args << ": " << bad.out;
  }
}

}  // namespace
}  // namespace kinhaptics::figures

namespace kinhaptics::figures {
namespace {

// A PNG's panel frame is one whole pixel of ink on each side, just outside the area: not a 2-pixel blur.
TEST(FigureFramesTest, APanelFrameIsOnePixelOfInkInAPng) {
  test::TempPath png("frame.png");
  std::unique_ptr<Figure> fig;
  ASSERT_FALSE(Figure::Create(png.str(), 200, 200, &fig).has_value());
  const PlotAxes ax{{40, 30, 120, 120}, 0, 1, 0, 1};
  fig->DrawAxes(ax, "", "", std::vector<double>{}, std::vector<double>{}, false);
  ASSERT_FALSE(fig->Finish().has_value());
  const test::Pixels p = test::LoadPng(png.str());
  const auto is_ink = [](const test::Pixels::Px& c) { return std::abs(c.r - ColorByte(kInk.r)) <= 1; };
  for (int y = 40; y < 140; y += 7) {
    EXPECT_TRUE(is_ink(p.At(39, y))) << y;  // left edge, the column left of the area
    EXPECT_EQ(p.At(38, y).r, 255) << y;     // paper on both sides
    EXPECT_EQ(p.At(40, y).r, 255) << y;
    EXPECT_TRUE(is_ink(p.At(160, y))) << y;  // right edge, the column right of it
    EXPECT_EQ(p.At(161, y).r, 255) << y;
  }
  for (int x = 50; x < 150; x += 7) {
    EXPECT_TRUE(is_ink(p.At(x, 29))) << x;
    EXPECT_EQ(p.At(x, 28).r, 255) << x;
    EXPECT_TRUE(is_ink(p.At(x, 150))) << x;
  }
}

// The five-bar's reach boundary lies under its type-1 curves' casing (its legs stretched or folded): it is
// not drawn, so the legend does not name it (Fig. 7). Moved off them, it is drawn.
TEST(MapLegendTest, AReachBoundaryHiddenUnderCurvesIsNotDrawnNorNamed) {
  mech::FiveBar fb;
  fb.l0 = 0.1;
  fb.l1 = fb.l2 = 0.12;
  fb.l3 = fb.l4 = 0.16;
  const mech::WorkspaceMap five = mech::ComputeMap(fb, mech::DefaultBox(fb), 400, 400);
  int reach = 0;
  for (std::size_t k = 0; k < five.curves.size(); ++k) {
    if (five.curves[k].kind != mech::CurveKind::kReachBoundary) continue;
    ++reach;
    EXPECT_FALSE(MapCurveDrawn(five, k, -1)) << k;
  }
  EXPECT_GT(reach, 0);
  // Moved off its curves by two cells, the same boundary is drawn.
  mech::WorkspaceMap moved = five;
  for (const mech::Curve& c : moved.curves) {
    if (c.kind != mech::CurveKind::kReachBoundary) continue;
    for (int v = c.begin; v < c.end; ++v) moved.curve_points[static_cast<std::size_t>(v)] *= 1.0 + 2 * moved.dx / 0.3;
  }
  bool drawn = false;
  for (std::size_t k = 0; k < moved.curves.size(); ++k) {
    drawn = drawn || (moved.curves[k].kind == mech::CurveKind::kReachBoundary && MapCurveDrawn(moved, k, -1));
  }
  EXPECT_TRUE(drawn);
}

// Fig. 11: above f1 the law is F = 0, drawn along the bottom of the plot; the definer's colour band lies
// below it, so every column of d in (f1, 1) shows the curve's colour somewhere.
TEST(FrictionFigureTest, TheZeroStretchAboveF1IsNotHiddenByTheColourBand) {
  test::TempPath png("friction.png");
  const test::Process p = test::RunHeadless("plot friction --c 1.5 --f1 0.5 --f2 0.1 --out '" + png.str() + "'", false);
  ASSERT_EQ(p.exit_code, 0);
  const test::Pixels px = test::LoadPng(png.str());
  ASSERT_GT(px.width, 0);
  // The plot spans x 70 .. 610 for d 0 .. 1 (paper_plot.cpp's layout): columns of d 0.55 .. 0.95.
  int columns = 0, shown = 0;
  for (int x = 70 + static_cast<int>(0.55 * 540); x < 70 + static_cast<int>(0.95 * 540); x += 5) {
    ++columns;
    bool magenta = false;
    for (int y = 0; y < px.height && !magenta; ++y) {
      const auto c = px.At(x, y);
      magenta = std::abs(c.r - ColorByte(kParallelSingularColor.r)) < 12 &&
                std::abs(c.g - ColorByte(kParallelSingularColor.g)) < 12 &&
                std::abs(c.b - ColorByte(kParallelSingularColor.b)) < 12;
    }
    shown += magenta;
  }
  EXPECT_EQ(shown, columns);
}

}  // namespace
}  // namespace kinhaptics::figures

namespace kinhaptics::figures {
namespace {

// `compare --plot` of the serial mode_change case: both behaviours' paths in the panels of the postures they
// are in, the start posture and the one changed to (it drew both over the start posture's map before).
TEST(ComparePlotTest, EachPathIsDrawnInThePanelOfTheModeItIsIn) {
  const Scene scene = DefaultScene();
  RunOptions o;
  o.case_name = "mode_change";
  o.mechanism = engine::MechanismKind::kSerial;
  const CompareResult r = CompareCase(scene, o);
  const StudyCase* c = scene.FindCase("mode_change", engine::MechanismKind::kSerial);
  ASSERT_NE(c, nullptr);
  test::TempPath png("compare_mode_change.png");
  std::vector<int> modes;
  ASSERT_FALSE(WriteCompareFigure(scene, *c, r, png.str(), &modes).has_value());
  EXPECT_EQ(modes, (std::vector<int>{0, 1}));  // posture +1, then -1
  EXPECT_GT(test::LoadPng(png.str()).width, 0);
}

}  // namespace
}  // namespace kinhaptics::figures
