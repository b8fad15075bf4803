// Tests the all-modes kinematics of mechanisms/fast_kinematics.h against the per-mode SolveInverse /
// SolveDirect of serial_arm.h and five_bar.h.
#include "kinhaptics/mechanisms/fast_kinematics.h"

#include <gtest/gtest.h>

#include <limits>
#include <random>

namespace kinhaptics::mechanisms {
namespace {

// Both implementations compute the same angles by different atan2 splits: a few ulps of pi.
constexpr double kAgreeTol = 1e-12;

double AngleDiff(double a, double b) { return std::abs(WrapAngle(a - b)); }

TEST(FastKinematicsTest, SerialBothPosturesMatchSolveInverse) {
  const SerialArm arm;
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  int solved = 0;
  for (int n = 0; n < 5000; ++n) {
    const Eigen::Vector2d p(u(rng), u(rng));
    const auto both = SolveInverseBoth(arm, p);
    for (int k = 0; k < 2; ++k) {
      const auto ref = SolveInverse(arm, p, k == 0 ? 1 : -1);
      ASSERT_EQ(both[k].has_value(), ref.has_value()) << p.transpose();
      if (!ref) continue;
      ++solved;
      EXPECT_LT(AngleDiff((*both[k])(0), (*ref)(0)), kAgreeTol);
      EXPECT_LT(AngleDiff((*both[k])(1), (*ref)(1)), kAgreeTol);
      EXPECT_LT((EndEffectorPosition(arm, *both[k]) - p).norm(), kAgreeTol);
      EXPECT_GT((*both[k])(0), -kPi);  // wrapped to (-pi, pi]
      EXPECT_LE((*both[k])(0), kPi);
    }
  }
  EXPECT_GT(solved, 2000);
}

TEST(FastKinematicsTest, FiveBarAllWorkingModesMatchSolveInverse) {
  const FiveBar fb;
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> ux(-0.25, 0.35), uy(-0.3, 0.3);
  int solved = 0;
  for (int n = 0; n < 5000; ++n) {
    const Eigen::Vector2d p(ux(rng), uy(rng));
    const auto all = SolveInverseAll(fb, p);
    for (int m = 0; m < 4; ++m) {
      const auto ref = SolveInverse(fb, p, kWorkingModes[m]);
      ASSERT_EQ(all[m].has_value(), ref.has_value()) << p.transpose();
      if (!ref) continue;
      ++solved;
      const FiveBarConfig& c = *all[m];
      EXPECT_LT(AngleDiff(c.theta1, ref->theta1), kAgreeTol);
      EXPECT_LT(AngleDiff(c.theta2, ref->theta2), kAgreeTol);
      EXPECT_LT(AngleDiff(c.theta3, ref->theta3), kAgreeTol);
      EXPECT_LT(AngleDiff(c.theta4, ref->theta4), kAgreeTol);
      EXPECT_TRUE(GetWorkingMode(c) == kWorkingModes[m]);
      EXPECT_LT((EndEffectorPosition(fb, c) - p).norm(), kAgreeTol);
    }
  }
  EXPECT_GT(solved, 4000);
}

// On and just off the legs' boundary circles (stretched and folded legs), the scaled intersection test of
// fast_kinematics.cpp gives the same solution count as five_bar.cpp, and the same angles where there are some.
TEST(FastKinematicsTest, FiveBarBoundaryCirclesGiveTheSameCountAsSolveInverse) {
  FiveBar fb;  // asymmetric, so that the two legs' circles differ
  fb.l2 = 0.13;
  fb.l4 = 0.15;
  const Eigen::Vector2d a2(fb.l0, 0.0);
  const struct {
    Eigen::Vector2d centre;
    double radius;
  } circles[] = {{{0.0, 0.0}, fb.l1 + fb.l3}, {{0.0, 0.0}, fb.l3 - fb.l1}, {a2, fb.l2 + fb.l4}, {a2, fb.l4 - fb.l2}};
  int with_solutions = 0, without = 0;
  for (const auto& c : circles) {
    for (const double scale : {1.0 - 1e-9, 1.0 - 1e-14, 1.0, 1.0 + 1e-14, 1.0 + 1e-9}) {
      for (int k = 0; k < 360; ++k) {
        const double t = 2.0 * kPi * (k + 0.5) / 360.0;
        const Eigen::Vector2d p = c.centre + scale * c.radius * Eigen::Vector2d(std::cos(t), std::sin(t));
        const auto all = SolveInverseAll(fb, p);
        for (int m = 0; m < 4; ++m) {
          const auto ref = SolveInverse(fb, p, kWorkingModes[m]);
          ASSERT_EQ(all[m].has_value(), ref.has_value()) << "scale " << scale << " at " << p.transpose();
          if (!ref) {
            ++without;
            continue;
          }
          ++with_solutions;
          // On a boundary a leg is stretched or folded: its angles are sqrt-sensitive to rounding of h^2.
          EXPECT_LT(AngleDiff(all[m]->theta1, ref->theta1), 1e-6);
          EXPECT_LT(AngleDiff(all[m]->theta2, ref->theta2), 1e-6);
          EXPECT_LT((EndEffectorPosition(fb, *all[m]) - p).norm(), 1e-9);
        }
      }
    }
  }
  EXPECT_GT(with_solutions, 1000);  // both outcomes are exercised
  EXPECT_GT(without, 1000);
}

TEST(FastKinematicsTest, FiveBarBothAssemblyModesMatchSolveDirect) {
  const FiveBar fb;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> t(-kPi, kPi);
  int solved = 0;
  for (int n = 0; n < 5000; ++n) {
    const Eigen::Vector2d q(t(rng), t(rng));
    const auto both = SolveDirectBoth(fb, q);
    for (int k = 0; k < 2; ++k) {
      const auto ref = SolveDirect(fb, q, k == 0 ? 1 : -1);
      ASSERT_EQ(both[k].has_value(), ref.has_value()) << q.transpose();
      if (!ref) continue;
      ++solved;
      EXPECT_LT(AngleDiff(both[k]->theta3, ref->theta3), kAgreeTol);
      EXPECT_LT(AngleDiff(both[k]->theta4, ref->theta4), kAgreeTol);
      EXPECT_EQ(AssemblyMode(*both[k]), k == 0 ? 1 : -1);
    }
  }
  EXPECT_GT(solved, 2000);
}

TEST(FastKinematicsTest, OutOfReachGivesNoSolution) {
  const SerialArm arm;
  const FiveBar fb;
  for (const auto& s : SolveInverseBoth(arm, {0.5, 0.0})) EXPECT_FALSE(s);
  for (const auto& s : SolveInverseBoth(arm, {0.01, 0.0})) EXPECT_FALSE(s);
  for (const auto& s : SolveInverseAll(fb, {0.0, 0.5})) EXPECT_FALSE(s);
  // A non-finite input is no solution, never a NaN angle; so is a point so far that its squares overflow.
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  for (const Eigen::Vector2d& bad : {Eigen::Vector2d(inf, 0.1), Eigen::Vector2d(0.1, -inf), Eigen::Vector2d(nan, 0.1),
                                     Eigen::Vector2d(1e160, 1e160), Eigen::Vector2d(-1e100, 3e140)}) {
    for (const auto& s : SolveInverseAll(fb, bad)) EXPECT_FALSE(s) << bad.transpose();
    for (const auto& s : SolveInverseBoth(arm, bad)) EXPECT_FALSE(s) << bad.transpose();
    if (!bad.allFinite()) {
      for (const auto& s : SolveDirectBoth(fb, bad)) EXPECT_FALSE(s) << bad.transpose();
    }
  }
  // On the outer circle |p| = l1 + l2: both postures are the stretched arm.
  const auto stretched = SolveInverseBoth(arm, {arm.l1 + arm.l2, 0.0});
  ASSERT_TRUE(stretched[0] && stretched[1]);
  EXPECT_LT(std::abs((*stretched[0])(1)), 1e-6);
  EXPECT_LT(std::abs((*stretched[1])(1)), 1e-6);
}

}  // namespace
}  // namespace kinhaptics::mechanisms
