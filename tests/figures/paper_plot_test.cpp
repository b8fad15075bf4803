// Tests figures/paper_plot.h (the paper's Figs. 3, 5, 6 and 11) and the titles map_image.h gives a linkage:
// a bad argument is one line naming the field and its value and writes nothing; each figure of a known case
// has its size and draws what it says where it says (the modes in their panels, the stops' shading).
#include "kinhaptics/figures/paper_plot.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "figure_check.h"
#include "kinhaptics/figures/map_image.h"
#include "kinhaptics/figures/palette.h"
#include "kinhaptics/figures/trajectory_plot.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "test_util.h"

namespace kinhaptics::figures {
namespace {

namespace mech = kinhaptics::mechanisms;

const mech::JointLimit kStops{true, -1.5708, 1.5708};

mech::FiveBar PaperFiveBar() { return mech::FiveBar{}; }  // the defaults: L0..L4 = 0.1, 0.12, 0.12, 0.16, 0.16 m

bool Is(const test::Pixels::Px& c, const Color& want) {  // within one step of rounding
  return std::abs(c.r - ColorByte(want.r)) <= 1 && std::abs(c.g - ColorByte(want.g)) <= 1 &&
         std::abs(c.b - ColorByte(want.b)) <= 1;
}
// Pixels of colour `want` in the rectangle [x0, x1) x [y0, y1).
int CountIn(const test::Pixels& p, int x0, int y0, int x1, int y1, const Color& want) {
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) n += Is(p.At(x, y), want);
  }
  return n;
}

struct BadCase {
  const char* name;
  std::optional<PlotArgFault> fault;                                    // Check's
  std::function<std::optional<std::string>(const std::string&)> write;  // the Write function on the same arguments
  const char* field;
  const char* value;  // as the fault quotes it
};

TEST(PaperPlotTest, ABadArgumentIsOneLineNamingTheFieldAndItsValueAndWritesNothing) {
  const LimitIndexPlot wide_margin{kStops, 5}, nan_margin{kStops, std::numeric_limits<double>::quiet_NaN()},
      reversed{{true, 1, 0}, 0.15};
  const FrictionPlot f2_above_f1{{1.5, 0.1, 0.5}};
  mech::FiveBar short_base = PaperFiveBar();
  short_base.l0 = -0.1;
  const AssemblyPlot apart{PaperFiveBar(), {3.0, 0.0}}, bad_lengths{short_base, {1.9, 1.2}};
  const WorkingModesPlot far{PaperFiveBar(), {0.5, 0.5}};
  TrajectoryFigureOptions few_cells;
  few_cells.cells = 10;
  const BadCase cases[] = {
      {"margin above half the range", Check(wide_margin),
       [&](const std::string& p) { return WriteLimitIndexFigure(wide_margin, p); }, "margin", "got 5"},
      {"margin not a number", Check(nan_margin),
       [&](const std::string& p) { return WriteLimitIndexFigure(nan_margin, p); }, "margin", "got nan"},
      {"stops reversed", Check(reversed), [&](const std::string& p) { return WriteLimitIndexFigure(reversed, p); },
       "stops", "min 1 and max 0"},
      {"f2 above f1", Check(f2_above_f1), [&](const std::string& p) { return WriteFrictionFigure(f2_above_f1, p); },
       "law", "f1 0.1 and f2 0.5"},
      {"legs apart", Check(apart), [&](const std::string& p) { return WriteAssemblyFigure(apart, p); }, "theta",
       "theta1, theta2 = 3,0 rad"},
      {"negative base", Check(bad_lengths), [&](const std::string& p) { return WriteAssemblyFigure(bad_lengths, p); },
       "five_bar", "-0.1"},
      {"P out of reach", Check(far), [&](const std::string& p) { return WriteWorkingModesFigure(far, p); }, "p_W",
       "P = 0.5,0.5 m"},
      {"too few cells", CheckTrajectoryCells(10),
       [&](const std::string& p) { return WriteTrajectoryFigure({}, {}, few_cells, p); }, "cells", "got 10"},
  };
  for (const BadCase& c : cases) {
    ASSERT_TRUE(c.fault.has_value()) << c.name;
    EXPECT_EQ(c.fault->field, c.field) << c.name;
    EXPECT_NE(c.fault->what.find(c.value), std::string::npos) << c.name << ": " << c.fault->what;
    test::TempPath png("bad_plot.png");
    const std::optional<std::string> e = c.write(png.str());
    ASSERT_TRUE(e.has_value()) << c.name;
    EXPECT_EQ(*e, ToString(*c.fault)) << c.name;
    EXPECT_EQ(e->rfind(std::string(c.field) + ": ", 0), 0u) << *e;
    EXPECT_EQ(e->find('\n'), std::string::npos) << *e;
    EXPECT_FALSE(std::filesystem::exists(png.str())) << c.name;
  }
  // The paper's own cases pass.
  EXPECT_FALSE(Check(LimitIndexPlot{kStops, 0.15}).has_value());
  EXPECT_FALSE(Check(AssemblyPlot{PaperFiveBar(), {1.9, 1.2}}).has_value());
  EXPECT_FALSE(Check(WorkingModesPlot{PaperFiveBar(), {0.05, 0.2}}).has_value());
  EXPECT_FALSE(CheckTrajectoryCells(64).has_value());
  EXPECT_TRUE(CheckTrajectoryCells(1025).has_value());
}

// A case with no scene or no study case is refused by name, before anything runs.
TEST(PaperPlotTest, ACaseTrajectoryWithoutItsCaseIsRefused) {
  CaseTrajectoryPlot plot;
  std::optional<PlotArgFault> f = Check(plot);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->field, "scene");
  plot.cells = 2000;
  f = Check(plot);
  ASSERT_TRUE(f.has_value());
  EXPECT_EQ(f->field, "cells");
  EXPECT_NE(f->what.find("got 2000"), std::string::npos) << f->what;
}

// Fig. 6: the left panel shows assembly +1 with the mouse's blue legs, the right one assembly -1 with the
// stylus's orange; P (magenta) in both. Panels: x 70 .. 315 and 375 .. 620 (panel side min(245, 270)).
TEST(PaperPlotTest, TheAssemblyFigureDrawsEachModeInItsOwnPanelAndColour) {
  test::TempPath png("assembly.png");
  FigureSize size;
  ASSERT_FALSE(WriteAssemblyFigure({PaperFiveBar(), {1.9, 1.2}}, png.str(), &size).has_value());
  EXPECT_EQ(size.width, kPaperPlotWidth);
  EXPECT_EQ(size.height, kPaperPlotHeight);
  const test::Pixels p = test::LoadPng(png.str());
  ASSERT_EQ(p.width, 640);
  ASSERT_EQ(p.height, 420);
  const int mid = 345;
  EXPECT_GT(CountIn(p, 0, 0, mid, p.height, kMouseColor), 200);
  EXPECT_EQ(CountIn(p, 0, 0, mid, p.height, kStylusColor), 0);
  EXPECT_GT(CountIn(p, mid, 0, p.width, p.height, kStylusColor), 200);
  EXPECT_EQ(CountIn(p, mid, 0, p.width, p.height, kMouseColor), 0);
  EXPECT_GT(CountIn(p, 0, 0, mid, p.height, kParallelSingularColor), 40);
  EXPECT_GT(CountIn(p, mid, 0, p.width, p.height, kParallelSingularColor), 40);
}

// Fig. 5: 2 x 2 panels of 250 units at x 70, 390 and y 86, 402, working mode k (kWorkingModes order) in
// panel k in aspect tint k, and no other mode's tint there.
TEST(PaperPlotTest, TheWorkingModesFigureDrawsModeKInPanelKInTintK) {
  test::TempPath png("working_modes.png");
  FigureSize size;
  ASSERT_FALSE(WriteWorkingModesFigure({PaperFiveBar(), {0.05, 0.2}}, png.str(), &size).has_value());
  EXPECT_EQ(size.width, 670);
  EXPECT_EQ(size.height, 728);
  const test::Pixels p = test::LoadPng(png.str());
  ASSERT_EQ(p.width, 670);
  ASSERT_EQ(p.height, 728);
  for (int panel = 0; panel < 4; ++panel) {
    const int x0 = 70 + (panel % 2) * 320, y0 = 86 + (panel / 2) * 316;
    for (int tint = 0; tint < 4; ++tint) {
      const int n = CountIn(p, x0, y0, x0 + 250, y0 + 250, AspectTint(static_cast<std::size_t>(tint)));
      if (tint == panel) {
        EXPECT_GT(n, 200) << "panel " << panel;
      } else {
        EXPECT_EQ(n, 0) << "panel " << panel << ", tint " << tint;
      }
    }
  }
}

// Fig. 5 in the vector formats (the command line's tests write the other three figures in each).
TEST(PaperPlotTest, TheWorkingModesFigureWritesValidSvgAndPdf) {
  test::TempPath svg("working_modes.svg"), pdf("working_modes.pdf");
  ASSERT_FALSE(WriteWorkingModesFigure({PaperFiveBar(), {0.05, 0.2}}, svg.str()).has_value());
  ASSERT_FALSE(WriteWorkingModesFigure({PaperFiveBar(), {0.05, 0.2}}, pdf.str()).has_value());
  std::string why;
  EXPECT_TRUE(test::IsWellFormedXml(test::ReadBytes(svg.str()), &why)) << why;
  EXPECT_TRUE(test::LooksLikePdf(test::ReadBytes(pdf.str())));
  EXPECT_EQ(test::RenderPdf(pdf.str(), 72).width, 670);
}

// Fig. 3: the plot spans x 70 .. 610 for theta from min - a quarter of the range to max + a quarter; beyond the
// stops (x 70 .. 160 and 520 .. 610 for +-1.5708 rad) the ground is grey 0.9, between them white.
TEST(PaperPlotTest, TheLimitIndexFigureShadesOnlyBeyondTheStops) {
  test::TempPath png("limit_index.png");
  ASSERT_FALSE(WriteLimitIndexFigure({kStops, 0.15}, png.str()).has_value());
  const test::Pixels p = test::LoadPng(png.str());
  ASSERT_EQ(p.width, 640);
  const Color shade{0.9, 0.9, 0.9};
  const int rows = 120, y0 = 84 + 60;  // a band of the plot's height clear of the curves' flat stretches
  EXPECT_GT(CountIn(p, 75, y0, 155, y0 + rows, shade), 80 * rows * 8 / 10);
  EXPECT_GT(CountIn(p, 525, y0, 605, y0 + rows, shade), 80 * rows * 8 / 10);
  EXPECT_LT(CountIn(p, 200, y0, 480, y0 + rows, shade), 280 * rows / 100);
}

TEST(MapTitleTest, NamesTheLinkageItsLengthsAndItsLimits) {
  mech::SerialArm arm;
  arm.l1 = 0.2;
  arm.l2 = 0.15;
  EXPECT_EQ(LinkageTitle(arm), "Serial RR arm, L1 = 0.2 m, L2 = 0.15 m");
  EXPECT_EQ(MapTitle(arm), "Serial RR arm, L1 = 0.2 m, L2 = 0.15 m, no\u00a0joint\u00a0limits");
  arm.limits[1] = kStops;
  EXPECT_EQ(MapTitle(arm),
            "Serial RR arm, L1 = 0.2 m, L2 = 0.15 m, \u03b82\u00a0\u2208\u00a0[-1.57,\u00a01.57]\u00a0rad");
  EXPECT_EQ(LinkageTitle(PaperFiveBar()), "Five-bar, L0..L4 = 0.1, 0.12, 0.12, 0.16, 0.16 m");
}

}  // namespace
}  // namespace kinhaptics::figures
