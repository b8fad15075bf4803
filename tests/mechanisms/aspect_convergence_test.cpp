// Tests the aspect labelling of mechanisms/workspace_map.cpp across grid sizes: 4-connected regions counted
// by area (kMinAspectArea), so that the aspect count of every mode is the same at 128, 256, 512, 1024 and
// 2048 cells, for symmetric and asymmetric geometries with and without joint limits, and equal to the count
// derived by hand where there is one.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::mechanisms {
namespace {

const int kSizes[] = {128, 256, 512, 1024, 2048};

FiveBar Bar(double l0, double l1, double l2, double l3, double l4) {
  FiveBar f;
  f.l0 = l0;
  f.l1 = l1;
  f.l2 = l2;
  f.l3 = l3;
  f.l4 = l4;
  return f;
}

struct FiveBarCase {
  std::string name;
  FiveBar fb;
  std::vector<int> hand_count;  ///< per mode, when derived by hand; empty otherwise
};

std::vector<FiveBarCase> FiveBars() {
  std::vector<FiveBarCase> out;
  // The issue's report: 3 aspects in mode (+,-) at 300, 4 at 512 and 5 at 800 cells before the fix.
  FiveBar issue = Bar(0.2, 0.15, 0.12, 0.2, 0.25);
  issue.limits[0] = {true, -1.0, 2.5};
  out.push_back({"issue_report_limits", issue, {}});
  out.push_back({"default", FiveBar{}, {}});
  FiveBar limited;
  limited.limits[0] = {true, -1.0, 2.5};
  limited.limits[1] = {true, 0.5, 3.5};
  out.push_back({"default_both_limits", limited, {}});
  // det A never vanishes (|B1 B2| in [0.1, 0.5] inside (|l3 - l4|, l3 + l4)) and the leg annuli do not
  // meet on the x axis: every working mode is an upper and a lower region, 2 aspects each.
  out.push_back({"no_parallel_singularity", Bar(0.30, 0.10, 0.10, 0.30, 0.26), {2, 2, 2, 2}});
  out.push_back({"asymmetric_1", Bar(0.2, 0.15, 0.12, 0.2, 0.25), {}});
  out.push_back({"asymmetric_2", Bar(0.05, 0.1, 0.14, 0.15, 0.12), {}});
  FiveBar asym2_lim = Bar(0.05, 0.1, 0.14, 0.15, 0.12);
  asym2_lim.limits[1] = {true, -0.5, 2.8};
  out.push_back({"asymmetric_2_limit", asym2_lim, {}});
  out.push_back({"asymmetric_3", Bar(0.15, 0.2, 0.1, 0.12, 0.25), {}});
  out.push_back({"asymmetric_4", Bar(0.12, 0.1, 0.1, 0.18, 0.15), {}});
  return out;
}

TEST(AspectConvergenceTest, FiveBarAspectCountsAreTheSameFrom128To2048Cells) {
  for (const FiveBarCase& g : FiveBars()) {
    std::vector<int> first;
    for (int n : kSizes) {
      const WorkspaceMap map = ComputeMap(g.fb, DefaultBox(g.fb), n, n);
      std::vector<int> counts;
      for (int m = 0; m < 4; ++m) counts.push_back(map.AspectCount(m));
      if (first.empty()) first = counts;
      EXPECT_EQ(counts, first) << g.name << " at " << n << " cells differs from 128";
      if (!g.hand_count.empty()) {
        EXPECT_EQ(counts, g.hand_count) << g.name << " at " << n;
      }
      for (const Aspect& a : map.aspects) EXPECT_GE(a.area, kMinAspectArea) << g.name;
    }
  }
}

TEST(AspectConvergenceTest, SerialAspectCountsAreTheSameFrom128To2048CellsAndMatchTheHandCount) {
  struct Case {
    std::string name;
    SerialArm arm;
    std::vector<int> hand_count;
  };
  std::vector<Case> cases;
  // No limits: each posture covers the annulus, bounded by its singular circles: 1 aspect each.
  cases.push_back({"no_limits", SerialArm{}, {1, 1}});
  // theta1 in [-pi/2, pi/2]: each posture's region is the image of a rectangle, 1 aspect each.
  SerialArm j1;
  j1.limits[0] = {true, -kPi / 2, kPi / 2};
  cases.push_back({"joint1_limits", j1, {1, 1}});
  // theta2 in [pi/2 + 0.4, pi/2 - 0.4 + 2 pi]: posture +1 loses a band of radii (two annuli), -1 keeps all.
  SerialArm j2;
  j2.limits[1] = {true, kPi / 2 + 0.4, kPi / 2 - 0.4 + 2.0 * kPi};
  cases.push_back({"joint2_gap", j2, {2, 1}});
  // Asymmetric links with theta2 limited inside posture +1: posture -1 is empty.
  SerialArm asym;
  asym.l1 = 0.25;
  asym.l2 = 0.1;
  asym.limits[1] = {true, 0.3, 2.8};
  cases.push_back({"asymmetric_joint2_in_one_posture", asym, {1, 0}});
  for (const Case& c : cases) {
    for (int n : kSizes) {
      const WorkspaceMap map = ComputeMap(c.arm, DefaultBox(c.arm), n, n);
      EXPECT_EQ((std::vector<int>{map.AspectCount(0), map.AspectCount(1)}), c.hand_count) << c.name << " at " << n;
    }
  }
}

}  // namespace
}  // namespace kinhaptics::mechanisms
