// Tests the workspace maps of mechanisms/workspace_map.h: aspect counts known by hand, cells against the
// analytic inverse kinematics, curves on det = 0 and on the limits, memory reuse, invalid input.
#include "kinhaptics/mechanisms/workspace_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::mechanisms {
namespace {

constexpr int kGrid = 256;
// Indices are stored as float: 24-bit mantissa, values in [0, 1].
constexpr double kFloatTol = 1e-6;

SerialArm DefaultArm() { return SerialArm{}; }

FiveBar DefaultFiveBar() { return FiveBar{}; }

// A five-bar whose distal links can never align: |B1 B2| spans [0.1, 0.5] m, strictly inside
// (|l3 - l4|, l3 + l4) = (0.04, 0.56) m, so det A = l3 l4 sin(t4 - t3) never vanishes.
FiveBar NoParallelSingularityFiveBar() {
  FiveBar fb;
  fb.l0 = 0.30;
  fb.l1 = 0.10;
  fb.l2 = 0.10;
  fb.l3 = 0.30;
  fb.l4 = 0.26;
  return fb;
}

double WrappedDiff(double a, double b) { return std::abs(WrapAngle(a - b)); }

TEST(WorkspaceMapTest, SerialArmWithoutLimitsHasTwoAspects) {
  const SerialArm arm = DefaultArm();
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  ASSERT_EQ(map.aspects.size(), 2u);
  EXPECT_EQ(map.AspectCount(0), 1);
  EXPECT_EQ(map.AspectCount(1), 1);
  // Each posture covers the whole annulus, area pi ((l1 + l2)^2 - (l1 - l2)^2) = 4 pi l1 l2.
  const double area = 4.0 * kPi * arm.l1 * arm.l2;
  // Area error of a cell classification: at most the cells the boundary crosses, length times diagonal.
  const double boundary = 2.0 * kPi * (arm.l1 + arm.l2 + std::abs(arm.l1 - arm.l2));
  const double tol = boundary * std::hypot(map.dx, map.dy);
  EXPECT_NEAR(map.aspects[0].area, area, tol);
  EXPECT_NEAR(map.aspects[1].area, area, tol);
}

TEST(WorkspaceMapTest, SerialJointOneLimitsKeepOneAspectPerPostureOfAreaTwoL1L2Range) {
  // Paper Fig. 2(b, c): theta1 in [-pi/2, pi/2]. Each posture's region is the image of the connected
  // rectangle [min, max] x (0, pi) (or (-pi, 0)) under a map without singularity inside, so it stays one
  // aspect, and its area is the integral of |det J| = l1 l2 |sin t2| over it: 2 l1 l2 (max - min).
  SerialArm arm = DefaultArm();
  arm.limits[0] = {true, -kPi / 2, kPi / 2};
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  ASSERT_EQ(map.aspects.size(), 2u);
  EXPECT_EQ(map.AspectCount(0), 1);
  EXPECT_EQ(map.AspectCount(1), 1);
  const double area = 2.0 * arm.l1 * arm.l2 * kPi;
  // Boundary: half of both circles plus two half circles of radius l2 (theta1 at a stop).
  const double boundary = kPi * (arm.l1 + arm.l2 + std::abs(arm.l1 - arm.l2)) + 2.0 * kPi * arm.l2;
  const double tol = boundary * std::hypot(map.dx, map.dy);
  for (const Aspect& a : map.aspects) EXPECT_NEAR(a.area, area, tol);
  // The union is larger than one aspect: inside it, one posture meets its joint limit.
  const long union_cells = std::count(map.reachable_any.begin(), map.reachable_any.end(), 1);
  EXPECT_GT(union_cells, map.aspects[0].cells + map.aspects[0].cells / 4);
}

TEST(WorkspaceMapTest, SerialJointTwoGapSplitsPosturePlusIntoTwoAspects) {
  // theta2 in [pi/2 + 0.4, pi/2 - 0.4 + 2 pi]: posture +1 (theta2 in (0, pi)) loses (pi/2 - 0.4, pi/2 + 0.4),
  // a band of radii, leaving two annuli; posture -1 keeps all of (-pi, 0). 2 + 1 = 3 aspects.
  SerialArm arm = DefaultArm();
  arm.limits[1] = {true, kPi / 2 + 0.4, kPi / 2 - 0.4 + 2.0 * kPi};
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  EXPECT_EQ(map.AspectCount(0), 2);
  EXPECT_EQ(map.AspectCount(1), 1);
  EXPECT_EQ(map.aspects.size(), 3u);
}

TEST(WorkspaceMapTest, SerialJointTwoWithinOnePostureLeavesTheOtherEmpty) {
  SerialArm arm = DefaultArm();
  arm.limits[1] = {true, 0.3, 2.8};
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  EXPECT_EQ(map.AspectCount(0), 1);
  EXPECT_EQ(map.AspectCount(1), 0);
  EXPECT_EQ(std::count(map.modes[1].reachable.begin(), map.modes[1].reachable.end(), 1), 0);
}

TEST(WorkspaceMapTest, FiveBarWithoutParallelSingularityHasTwoAspectsPerWorkingMode) {
  // det A never vanishes (see NoParallelSingularityFiveBar); the two leg annuli do not meet on the x axis
  // (|x| in [0.2, 0.4] and |x - 0.3| in [0.16, 0.36] have no common x), so each working mode's region is an
  // upper and a lower part: 4 modes x 2 = 8 aspects, each of one assembly mode, mirror images in y.
  const FiveBar fb = NoParallelSingularityFiveBar();
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), kGrid, kGrid);
  EXPECT_EQ(map.aspects.size(), 8u);
  for (int m = 0; m < 4; ++m) EXPECT_EQ(map.AspectCount(m), 2) << "mode " << m;
  for (const Curve& c : map.curves) EXPECT_NE(c.kind, CurveKind::kParallelSingularity);
}

// Aspects of mode m as sorted (assembly mode, cells) pairs.
std::vector<std::pair<int, int>> AspectSignature(const WorkspaceMap& map, int m, bool flip_assembly) {
  std::vector<std::pair<int, int>> out;
  for (const Aspect& a : map.aspects) {
    if (a.mode == m) out.push_back({flip_assembly ? -a.assembly_mode : a.assembly_mode, a.cells});
  }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(WorkspaceMapTest, FiveBarAspectsFollowTheMechanismsMirrorSymmetries) {
  // Mirror y -> -y reverses every cross product: (s1, s2, assembly) -> (-s1, -s2, -assembly), so mode
  // (+,+) <-> (-,-) and (+,-) <-> (-,+) with the assembly mode flipped. With l1 = l2 and l3 = l4, the mirror
  // x -> l0 - x swaps the legs as well: (s1, s2, assembly) -> (-s2, -s1, assembly). The default box and grid
  // are symmetric under both, so the aspects match cell for cell.
  const FiveBar fb = DefaultFiveBar();
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), kGrid, kGrid);
  EXPECT_EQ(AspectSignature(map, 0, false), AspectSignature(map, 3, true));
  EXPECT_EQ(AspectSignature(map, 1, false), AspectSignature(map, 2, true));
  EXPECT_EQ(AspectSignature(map, 0, false), AspectSignature(map, 3, false));
  // The parallel singularity splits every working mode into at least one aspect per assembly mode.
  for (int m = 0; m < 4; ++m) {
    const auto sig = AspectSignature(map, m, false);
    EXPECT_GE(sig.size(), 2u);
    EXPECT_EQ(sig.front().first, -1);
    EXPECT_EQ(sig.back().first, 1);
  }
}

TEST(WorkspaceMapTest, AspectCountsDoNotDependOnTheGridSize) {
  const FiveBar fb = DefaultFiveBar();
  const WorkspaceMap coarse = ComputeMap(fb, DefaultBox(fb), 256, 256);
  const WorkspaceMap fine = ComputeMap(fb, DefaultBox(fb), 512, 512);
  for (int m = 0; m < 4; ++m) EXPECT_EQ(coarse.AspectCount(m), fine.AspectCount(m)) << "mode " << m;
}

TEST(WorkspaceMapTest, AssemblyModeIsConstantInEveryAspect) {
  FiveBar fb = DefaultFiveBar();
  fb.limits[0] = {true, 0.0, kPi};
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), kGrid, kGrid);
  for (int m = 0; m < 4; ++m) {
    for (int k = 0; k < map.Cells(); ++k) {
      const int a = map.modes[m].aspect[k];
      if (a < 0) continue;
      ASSERT_EQ(map.aspects[a].mode, m);
      ASSERT_EQ(map.modes[m].assembly[k], map.aspects[a].assembly_mode);
      ASSERT_EQ(map.modes[m].reachable[k], 1);
      ASSERT_GT(map.modes[m].index[k], 0.0f);
    }
  }
}

TEST(WorkspaceMapTest, SerialCellsAgreeWithSolveInverse) {
  SerialArm arm = DefaultArm();
  arm.limits[0] = {true, -1.0, 2.0};
  arm.limits[1] = {true, -2.5, 2.0};
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  std::mt19937 rng(20261213);
  std::uniform_int_distribution<int> cell(0, map.Cells() - 1);
  int reachable = 0;
  for (int n = 0; n < 4000; ++n) {
    const int k = cell(rng);
    const Eigen::Vector2d p = map.CellCenter(k % map.nx, k / map.nx);
    bool any = false;
    for (int m = 0; m < 2; ++m) {
      const auto q = SolveInverse(arm, p, m == 0 ? 1 : -1);
      const bool in = q && WithinLimits(arm, *q);
      any |= in;
      ASSERT_EQ(map.modes[m].reachable[k] != 0, in) << "p " << p.transpose() << " mode " << m;
      if (!in) continue;
      ++reachable;
      EXPECT_NEAR(map.modes[m].index[k], SingularityIndex(*q), kFloatTol);
      EXPECT_NEAR(map.modes[m].limit_index[k], JointLimitIndex(arm, *q), kFloatTol);
    }
    ASSERT_EQ(map.reachable_any[k] != 0, any);
  }
  EXPECT_GT(reachable, 1000);  // the sample saw the workspace, not only the empty corners
}

TEST(WorkspaceMapTest, FiveBarCellsAgreeWithSolveInverse) {
  FiveBar fb = DefaultFiveBar();
  fb.limits[0] = {true, -0.5, 2.5};
  fb.limits[1] = {true, 0.4, 3.5};
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), kGrid, kGrid);
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> cell(0, map.Cells() - 1);
  int reachable = 0;
  for (int n = 0; n < 4000; ++n) {
    const int k = cell(rng);
    const Eigen::Vector2d p = map.CellCenter(k % map.nx, k / map.nx);
    for (int m = 0; m < 4; ++m) {
      const auto c = SolveInverse(fb, p, kWorkingModes[m]);
      const bool in = c && WithinLimits(fb, *c);
      ASSERT_EQ(map.modes[m].reachable[k] != 0, in) << "p " << p.transpose() << " mode " << m;
      if (!in) continue;
      ++reachable;
      EXPECT_NEAR(map.modes[m].index_a[k], IndexA(*c), kFloatTol);
      EXPECT_NEAR(map.index_b[k], IndexB(*c), kFloatTol);
      EXPECT_NEAR(map.modes[m].index[k], IndexA(*c) * IndexB(*c), kFloatTol);
      EXPECT_NEAR(map.modes[m].limit_index[k], JointLimitIndex(fb, *c), kFloatTol);
      EXPECT_EQ(map.modes[m].assembly[k], AssemblyMode(*c));
    }
  }
  EXPECT_GT(reachable, 1000);
}

// Distance of p from the nearest of two circles about c [m].
double CircleDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double r_outer, double r_inner) {
  const double d = (p - c).norm();
  return std::min(std::abs(d - r_outer), std::abs(d - r_inner));
}

TEST(WorkspaceMapTest, SerialSingularityCurvesLieOnTheCirclesOfSinThetaTwoZero) {
  SerialArm arm = DefaultArm();
  arm.limits[0] = {true, -kPi / 2, kPi / 2};
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  // Linear interpolation of the smooth field sin^2 t2 misplaces its zero by O(h^2 / R): far below h / 20.
  const double tol = 0.05 * map.dx;
  int vertices = 0;
  for (const Curve& c : map.curves) {
    if (c.kind != CurveKind::kSerialSingularity) continue;
    for (int v = c.begin; v < c.end; ++v) {
      const Eigen::Vector2d& p = map.curve_points[v];
      ASSERT_LT(CircleDistance(p, {0, 0}, arm.l1 + arm.l2, std::abs(arm.l1 - arm.l2)), tol);
      ++vertices;
    }
  }
  EXPECT_GT(vertices, 100);
}

TEST(WorkspaceMapTest, FiveBarCurvesLieOnTheirDeterminantsZero) {
  const FiveBar fb = DefaultFiveBar();
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), kGrid, kGrid);
  const double tol_type1 = 0.05 * map.dx;  // as for the serial arm: smooth field, O(h^2) error
  // sin(t4 - t3) has a gradient of order 1 / l3 per metre inside the workspace; its zero is misplaced by
  // much less than a quarter cell: |sin| < h / (4 l3). (Measured: 1.6e-3 at 256 cells, tol 3.6e-3.)
  const double tol_type2 = 0.25 * map.dx / fb.l3;
  // At the curves' ends on a reach circle sin(t4 - t3) goes like sqrt(distance), slope unbounded: the
  // vertices within a tenth of a cell of a circle are checked for position only (by the type-1 test).
  const double end_band = 0.1 * map.dx;
  int type1 = 0, type2 = 0;
  double worst_type2 = 0;
  for (const Curve& c : map.curves) {
    for (int v = c.begin; v < c.end; ++v) {
      const Eigen::Vector2d& p = map.curve_points[v];
      if (c.kind == CurveKind::kSerialSingularity) {
        const Eigen::Vector2d base = c.joint == 0 ? Eigen::Vector2d(0, 0) : Eigen::Vector2d(fb.l0, 0);
        const double lp = c.joint == 0 ? fb.l1 : fb.l2, ld = c.joint == 0 ? fb.l3 : fb.l4;
        ASSERT_LT(CircleDistance(p, base, lp + ld, std::abs(lp - ld)), tol_type1);
        ++type1;
      } else if (c.kind == CurveKind::kParallelSingularity) {
        const auto cfg = SolveInverse(fb, p, kWorkingModes[c.mode]);
        if (!cfg) continue;  // a curve end just beyond the boundary
        if (CircleDistance(p, {0, 0}, fb.l1 + fb.l3, std::abs(fb.l1 - fb.l3)) < end_band ||
            CircleDistance(p, {fb.l0, 0}, fb.l2 + fb.l4, std::abs(fb.l2 - fb.l4)) < end_band) {
          continue;
        }
        worst_type2 = std::max(worst_type2, IndexA(*cfg));
        ++type2;
      }
    }
  }
  EXPECT_LT(worst_type2, tol_type2);
  EXPECT_GT(type1, 100);
  EXPECT_GT(type2, 100);
}

TEST(WorkspaceMapTest, JointLimitCurvesLieOnTheStops) {
  FiveBar fb = DefaultFiveBar();
  fb.limits[0] = {true, 0.0, kPi};
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), kGrid, kGrid);
  // The limit proxy dot(u1, m) - cos(hr) is smooth in p; its zero is off by a small fraction of a cell,
  // i.e. an angle error below h / l1 at the elbow.
  const double tol = map.dx / fb.l1;
  int vertices = 0;
  for (const Curve& c : map.curves) {
    if (c.kind != CurveKind::kJointLimit) continue;
    ASSERT_EQ(c.joint, 0);
    for (int v = c.begin; v < c.end; ++v) {
      const auto cfg = SolveInverse(fb, map.curve_points[v], kWorkingModes[c.mode]);
      if (!cfg) continue;
      const double d = std::min(WrappedDiff(cfg->theta1, 0.0), WrappedDiff(cfg->theta1, kPi));
      ASSERT_LT(d, tol) << map.curve_points[v].transpose();
      ++vertices;
    }
  }
  EXPECT_GT(vertices, 50);
}

TEST(WorkspaceMapTest, CurvesAreTaggedAndClosedWhereTheyShouldBe) {
  const SerialArm arm = DefaultArm();
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), kGrid, kGrid);
  int singular = 0, reach = 0;
  for (const Curve& c : map.curves) {
    EXPECT_NE(c.kind, CurveKind::kParallelSingularity);
    EXPECT_NE(c.kind, CurveKind::kJointLimit);
    EXPECT_TRUE(c.closed);  // without limits both circles are whole
    EXPECT_GE(c.end - c.begin, 8);
    if (c.kind == CurveKind::kSerialSingularity) {
      ++singular;
      EXPECT_TRUE(c.mode == 0 || c.mode == 1);  // each posture has its own det J = 0 curves
    }
    if (c.kind == CurveKind::kReachBoundary) {
      ++reach;
      EXPECT_EQ(c.mode, -1);
    }
  }
  EXPECT_EQ(singular, 4);  // two circles per posture
  EXPECT_EQ(reach, 2);
}

TEST(WorkspaceMapTest, DefaultBoxesLeaveTheBorderCellsUnreachable) {
  const SerialArm arm = DefaultArm();
  const FiveBar fb = DefaultFiveBar();
  for (const WorkspaceMap& map :
       {ComputeMap(arm, DefaultBox(arm), 128, 128), ComputeMap(fb, DefaultBox(fb), 128, 128)}) {
    for (int i = 0; i < map.nx; ++i) {
      EXPECT_EQ(map.reachable_any[i], 0);
      EXPECT_EQ(map.reachable_any[(map.ny - 1) * map.nx + i], 0);
      EXPECT_EQ(map.reachable_any[i * map.nx], 0);
      EXPECT_EQ(map.reachable_any[i * map.nx + map.nx - 1], 0);
    }
  }
}

TEST(WorkspaceMapTest, CellOfInvertsCellCenter) {
  const SerialArm arm = DefaultArm();
  const WorkspaceMap map = ComputeMap(arm, DefaultBox(arm), 64, 32);
  EXPECT_EQ(map.CellOf(map.CellCenter(5, 7)), 7 * 64 + 5);
  EXPECT_EQ(map.CellOf({10.0, 0.0}), -1);
  EXPECT_EQ(map.CellOf({std::nan(""), 0.0}), -1);
}

TEST(WorkspaceMapTest, InvalidGridOrBoxThrows) {
  const SerialArm arm = DefaultArm();
  EXPECT_THROW(ComputeMap(arm, DefaultBox(arm), 1, 64), std::invalid_argument);
  EXPECT_THROW(ComputeMap(arm, DefaultBox(arm), 64, 5000), std::invalid_argument);
  EXPECT_THROW(ComputeMap(arm, MapBox{{0.1, 0.0}, {0.1, 1.0}}, 64, 64), std::invalid_argument);
  EXPECT_THROW(ComputeMap(arm, MapBox{{0.0, 0.0}, {INFINITY, 1.0}}, 64, 64), std::invalid_argument);
  SerialArm bad = arm;
  bad.l1 = -1;
  EXPECT_THROW(ComputeMap(bad, DefaultBox(arm), 64, 64), std::invalid_argument);
  FiveBar fb;
  fb.l3 = 0.0;
  EXPECT_THROW(ComputeMap(fb, MapBox{}, 64, 64), std::invalid_argument);
}

}  // namespace
}  // namespace kinhaptics::mechanisms
