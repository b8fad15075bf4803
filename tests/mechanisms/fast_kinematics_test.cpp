// Tests the all-modes kinematics of mechanisms/fast_kinematics.h against the per-mode SolveInverse /
// SolveDirect of serial_arm.h and five_bar.h.
#include "kinhaptics/mechanisms/fast_kinematics.h"

#include <gtest/gtest.h>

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
  // On the outer circle |p| = l1 + l2: both postures are the stretched arm.
  const auto stretched = SolveInverseBoth(arm, {arm.l1 + arm.l2, 0.0});
  ASSERT_TRUE(stretched[0] && stretched[1]);
  EXPECT_LT(std::abs((*stretched[0])(1)), 1e-6);
  EXPECT_LT(std::abs((*stretched[1])(1)), 1e-6);
}

}  // namespace
}  // namespace kinhaptics::mechanisms
