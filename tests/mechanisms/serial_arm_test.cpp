// Tests the serial RR arm of mechanisms/serial_arm.h: kinematics, Jacobian, modes, indices, validation.
#include "kinhaptics/mechanisms/serial_arm.h"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <random>

namespace kinhaptics::mechanisms {
namespace {

// Round trips are exact up to a few ulps of the link lengths (0.1 m scale): 1e-12 m / rad is the bar.
constexpr double kRoundTripTol = 1e-12;
// Central differences with h = 1e-6 have O(h^2) truncation (~1e-12) and O(eps/h) rounding (~1e-10).
constexpr double kFiniteDiffTol = 1e-8;

SerialArm Arm() {
  SerialArm arm;
  arm.l1 = 0.20;
  arm.l2 = 0.15;
  return arm;
}

TEST(SerialArmTest, DirectKinematicsMatchesTheFormulaOfSpec) {
  const SerialArm arm = Arm();
  const Eigen::Vector2d p = EndEffectorPosition(arm, {kPi / 2, -kPi / 2});
  EXPECT_NEAR(p.x(), 0.15, kRoundTripTol);
  EXPECT_NEAR(p.y(), 0.20, kRoundTripTol);
  const Eigen::Vector2d s = ElbowPosition(arm, {kPi / 2, 0.3});
  EXPECT_NEAR(s.x(), 0.0, kRoundTripTol);
  EXPECT_NEAR(s.y(), 0.20, kRoundTripTol);
}

TEST(SerialArmTest, InverseAfterDirectRecoversBothPostures) {
  const SerialArm arm = Arm();
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng));
    if (std::abs(std::sin(q.y())) < 1e-3) continue;  // near-singular: the posture is ill-defined
    const Eigen::Vector2d p = EndEffectorPosition(arm, q);
    const auto sol = SolveInverse(arm, p, Posture(q));
    ASSERT_TRUE(sol.has_value());
    EXPECT_NEAR(WrapAngle(sol->x() - q.x()), 0.0, kRoundTripTol);
    EXPECT_NEAR(WrapAngle(sol->y() - q.y()), 0.0, kRoundTripTol);
    const auto other = SolveInverse(arm, p, -Posture(q));
    ASSERT_TRUE(other.has_value());
    EXPECT_EQ(Posture(*other), -Posture(q));
    EXPECT_LT((EndEffectorPosition(arm, *other) - p).norm(), kRoundTripTol);
    ++checked;
  }
  EXPECT_GT(checked, 1900);
}

TEST(SerialArmTest, DirectAfterInverseHitsThePointInEveryPosture) {
  const SerialArm arm = Arm();
  for (double r = 0.06; r < 0.35; r += 0.01) {
    for (double a = -3.0; a < 3.1; a += 0.25) {
      const Eigen::Vector2d p(r * std::cos(a), r * std::sin(a));
      for (int posture : {1, -1}) {
        const auto q = SolveInverse(arm, p, posture);
        ASSERT_TRUE(q.has_value()) << r << " " << a;
        EXPECT_LT((EndEffectorPosition(arm, *q) - p).norm(), kRoundTripTol);
        EXPECT_EQ(Posture(*q), posture);
        EXPECT_GT(q->x(), -kPi);
        EXPECT_LE(q->x(), kPi);
      }
    }
  }
}

TEST(SerialArmTest, SolutionCountInsideOnBoundaryAndOutside) {
  const SerialArm arm = Arm();
  EXPECT_TRUE(SolveInverse(arm, {0.2, 0.1}, 1).has_value());
  EXPECT_TRUE(SolveInverse(arm, {0.2, 0.1}, -1).has_value());
  // Outer boundary |p| = l1 + l2: one configuration, stretched, both postures coincide.
  const auto a = SolveInverse(arm, {0.35, 0.0}, 1);
  const auto b = SolveInverse(arm, {0.35, 0.0}, -1);
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->y(), 0.0, 1e-7);
  EXPECT_NEAR((*a - *b).norm(), 0.0, 1e-7);
  // Inner boundary |p| = l1 - l2: folded.
  const auto c = SolveInverse(arm, {0.0, 0.05}, 1);
  ASSERT_TRUE(c);
  EXPECT_NEAR(std::abs(c->y()), kPi, 1e-7);
  EXPECT_FALSE(SolveInverse(arm, {0.36, 0.0}, 1).has_value());
  EXPECT_FALSE(SolveInverse(arm, {0.0, 0.04}, -1).has_value());
}

TEST(SerialArmTest, JacobianMatchesCentralDifference) {
  const SerialArm arm = Arm();
  constexpr double h = 1e-6;
  for (double t1 = -3.0; t1 <= 3.0; t1 += 0.5) {
    for (double t2 = -3.0; t2 <= 3.0; t2 += 0.5) {
      const Eigen::Vector2d q(t1, t2);
      const Eigen::Matrix2d j = Jacobian(arm, q);
      for (int k = 0; k < 2; ++k) {
        Eigen::Vector2d dq = Eigen::Vector2d::Zero();
        dq[k] = h;
        const Eigen::Vector2d col = (EndEffectorPosition(arm, q + dq) - EndEffectorPosition(arm, q - dq)) / (2 * h);
        EXPECT_LT((col - j.col(k)).norm(), kFiniteDiffTol) << t1 << " " << t2;
      }
      EXPECT_NEAR(j.determinant(), JacobianDeterminant(arm, q), 1e-15);
    }
  }
}

TEST(SerialArmTest, SingularWhereSinTheta2VanishesOnTheBoundaryCircles) {
  const SerialArm arm = Arm();
  for (double t1 = -3.0; t1 <= 3.0; t1 += 0.7) {
    for (double t2 : {0.0, kPi}) {
      const Eigen::Vector2d q(t1, t2);
      EXPECT_NEAR(JacobianDeterminant(arm, q), 0.0, 1e-15);
      EXPECT_NEAR(SingularityIndex(q), 0.0, 1e-15);
      const double r = EndEffectorPosition(arm, q).norm();
      EXPECT_NEAR(r, t2 == 0.0 ? arm.l1 + arm.l2 : arm.l1 - arm.l2, 1e-14);
    }
  }
  EXPECT_NEAR(SingularityIndex({0.3, kPi / 2}), 1.0, 1e-15);
}

TEST(SerialArmTest, PostureIsTheSignOfSinTheta2) {
  EXPECT_EQ(Posture({0.0, 0.5}), 1);
  EXPECT_EQ(Posture({0.0, -0.5}), -1);
  EXPECT_EQ(Posture({0.0, 3.0}), 1);
  EXPECT_EQ(Posture({0.0, -3.0}), -1);
  EXPECT_EQ(Posture({0.0, 4.0}), -1);  // 4 rad is -2.28 rad wrapped
}

TEST(SerialArmTest, JointLimitIndexRisesOverTheMarginOfEitherJoint) {
  SerialArm arm = Arm();
  arm.limits[0] = {true, -1.0, 1.0};
  arm.limit_margin = 0.2;
  EXPECT_DOUBLE_EQ(JointLimitIndex(arm, {0.0, 1.0}), 0.0);
  EXPECT_NEAR(JointLimitIndex(arm, {0.9, 1.0}), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(JointLimitIndex(arm, {1.0, 1.0}), 1.0);
  EXPECT_TRUE(WithinLimits(arm, {0.99, 3.0}));
  EXPECT_FALSE(WithinLimits(arm, {1.01, 0.0}));
  arm.limits[1] = {true, 0.1, 2.0};
  EXPECT_NEAR(JointLimitIndex(arm, {0.0, 0.15}), 0.75, 1e-12);
}

// Each fault names its parameter (the link of a length, the joint of a limit) and says the value.
TEST(SerialArmTest, ValidateRejectsEachInvalidField) {
  const auto names = [](const SerialArm& a, ParamId id, int index) {
    const auto e = Validate(a);
    return e.has_value() && e->id == id && e->index == index;
  };
  SerialArm arm = Arm();
  EXPECT_FALSE(Validate(arm).has_value());
  arm.l1 = -0.1;
  ASSERT_TRUE(Validate(arm).has_value());
  EXPECT_TRUE(names(arm, ParamId::kLength, 0));
  EXPECT_NE(Validate(arm)->what.find("-0.1"), std::string::npos);
  EXPECT_THROW(ValidateOrThrow(arm), std::invalid_argument);
  arm = Arm();
  arm.l2 = std::nan("");
  EXPECT_TRUE(names(arm, ParamId::kLength, 1));
  arm = Arm();
  arm.l2 = 0.0;
  EXPECT_TRUE(names(arm, ParamId::kLength, 1));
  arm = Arm();
  arm.l1 = 1e12;  // beyond any teaching linkage (and its squares overflow): at most 10 m
  ASSERT_TRUE(names(arm, ParamId::kLength, 0));
  EXPECT_EQ(Validate(arm)->what, "must be > 0 and at most 10 [m], got 1e+12");
  arm.l1 = 10.0;
  EXPECT_FALSE(Validate(arm).has_value());
  arm = Arm();
  arm.limits[0] = {true, 1.0, 0.5};
  EXPECT_TRUE(names(arm, ParamId::kJointLimit, 0));
  arm = Arm();
  arm.limits[1] = {true, -4.0, 4.0};
  EXPECT_TRUE(names(arm, ParamId::kJointLimit, 1));
  arm = Arm();
  arm.limit_margin = 0.0;
  EXPECT_TRUE(names(arm, ParamId::kLimitMargin, -1));
}

}  // namespace
}  // namespace kinhaptics::mechanisms
