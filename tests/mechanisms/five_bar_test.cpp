// Tests the five-bar of mechanisms/five_bar.h: direct and inverse solutions in every mode, A and B against
// central differences, singular sets, mode signs and validation.
#include "kinhaptics/mechanisms/five_bar.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <random>

namespace kinhaptics::mechanisms {
namespace {

// Round trips: a few ulps of 0.1 m links, amplified near (but not at) singular points; 1e-12 is the bar.
constexpr double kRoundTripTol = 1e-12;
// Central differences, h = 1e-7 rad: truncation O(h^2 |d3p|) ~ 1e-14, rounding O(eps / h) ~ 1e-9 m/rad.
constexpr double kFiniteDiffTol = 1e-6;
// Near a singularity the solutions are ill-conditioned: rounding grows like eps / index. Away from
// index < 1e-3 it stays below ~1e-13, so round trips are checked there.
constexpr double kWellConditioned = 1e-3;

FiveBar Default() { return FiveBar{}; }

double AngleDiff(double a, double b) { return std::abs(WrapAngle(a - b)); }

TEST(FiveBarTest, LoopClosesInEveryDirectSolution) {
  const FiveBar fb = Default();
  for (double t1 = -3.0; t1 <= 3.0; t1 += 0.3) {
    for (double t2 = -3.0; t2 <= 3.0; t2 += 0.3) {
      for (int am : {1, -1}) {
        const auto c = SolveDirect(fb, {t1, t2}, am);
        if (!c) continue;
        const Eigen::Vector2d p1 =
            ElbowB1(fb, c->theta1) + fb.l3 * Eigen::Vector2d(std::cos(c->theta3), std::sin(c->theta3));
        const Eigen::Vector2d p2 =
            ElbowB2(fb, c->theta2) + fb.l4 * Eigen::Vector2d(std::cos(c->theta4), std::sin(c->theta4));
        EXPECT_LT((p1 - p2).norm(), kRoundTripTol);
        if (IndexA(*c) > 1e-6) {
          EXPECT_EQ(AssemblyMode(*c), am);
        }
      }
    }
  }
}

TEST(FiveBarTest, InverseAfterDirectRoundTripsInEveryMode) {
  const FiveBar fb = Default();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  int checked = 0;
  for (int i = 0; i < 4000; ++i) {
    const Eigen::Vector2d q(angle(rng), angle(rng));
    for (int am : {1, -1}) {
      const auto c = SolveDirect(fb, q, am);
      if (!c || IndexB(*c) < kWellConditioned || IndexA(*c) < kWellConditioned) continue;
      const Eigen::Vector2d p = EndEffectorPosition(fb, *c);
      const auto back = SolveInverse(fb, p, GetWorkingMode(*c));
      ASSERT_TRUE(back.has_value());
      EXPECT_LT(AngleDiff(back->theta1, c->theta1), kRoundTripTol);
      EXPECT_LT(AngleDiff(back->theta2, c->theta2), kRoundTripTol) << IndexA(*c) << " " << IndexB(*c);
      EXPECT_LT(AngleDiff(back->theta3, c->theta3), kRoundTripTol);
      EXPECT_LT(AngleDiff(back->theta4, c->theta4), kRoundTripTol);
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(FiveBarTest, DirectAfterInverseRoundTripsInEveryWorkingMode) {
  const FiveBar fb = Default();
  int checked = 0;
  for (double x = -0.2; x <= 0.3; x += 0.01) {
    for (double y = -0.3; y <= 0.3; y += 0.01) {
      const Eigen::Vector2d p(x, y);
      for (const WorkingMode m : kWorkingModes) {
        const auto c = SolveInverse(fb, p, m);
        if (!c) continue;
        EXPECT_LT((EndEffectorPosition(fb, *c) - p).norm(), kRoundTripTol);
        if (IndexB(*c) > 1e-6) {
          EXPECT_EQ(GetWorkingMode(*c), m);
        }
        if (IndexA(*c) < kWellConditioned || IndexB(*c) < kWellConditioned) continue;
        const auto d = SolveDirect(fb, c->Actuated(), AssemblyMode(*c));
        ASSERT_TRUE(d.has_value());
        EXPECT_LT((EndEffectorPosition(fb, *d) - p).norm(), kRoundTripTol) << IndexA(*c) << " " << IndexB(*c);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 2000);
}

TEST(FiveBarTest, VelocityEquationsMatchCentralDifferences) {
  const FiveBar fb = Default();
  constexpr double h = 1e-7;
  int checked = 0;
  for (double t1 = -3.0; t1 <= 3.0; t1 += 0.4) {
    for (double t2 = -3.0; t2 <= 3.0; t2 += 0.4) {
      for (int am : {1, -1}) {
        const auto c = SolveDirect(fb, {t1, t2}, am);
        if (!c || IndexA(*c) < 0.05) continue;  // J blows up at parallel singularities
        const auto j = Jacobian(fb, *c);
        ASSERT_TRUE(j.has_value());
        const Eigen::Matrix2d a = MatrixA(fb, *c), b = MatrixB(fb, *c);
        for (int k = 0; k < 2; ++k) {
          Eigen::Vector2d dq = Eigen::Vector2d::Zero();
          dq[k] = h;
          const auto plus = SolveDirect(fb, c->Actuated() + dq, am);
          const auto minus = SolveDirect(fb, c->Actuated() - dq, am);
          ASSERT_TRUE(plus && minus);
          const Eigen::Vector2d dp = (EndEffectorPosition(fb, *plus) - EndEffectorPosition(fb, *minus)) / (2 * h);
          EXPECT_LT((dp - j->col(k)).norm(), kFiniteDiffTol) << t1 << " " << t2 << " " << am;
          // A dp = B dq, row by row, with B's entries as CONVENTIONS.md writes them (l1 l3, not the paper's l2 l3).
          EXPECT_LT((a * dp - b.col(k)).norm(), kFiniteDiffTol);
        }
        EXPECT_NEAR(a.determinant(), DeterminantA(fb, *c), 1e-15);
        EXPECT_NEAR(b.determinant(), DeterminantB(fb, *c), 1e-15);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(FiveBarTest, AsymmetricGeometryUsesL1InRowOneOfB) {
  // With l1 != l2 the paper's typo (l2 l3 in B11) would fail this check.
  FiveBar fb;
  fb.l0 = 0.08;
  fb.l1 = 0.10;
  fb.l2 = 0.14;
  fb.l3 = 0.17;
  fb.l4 = 0.13;
  const auto c = SolveInverse(fb, {0.03, 0.18}, {1, -1});
  ASSERT_TRUE(c.has_value());
  constexpr double h = 1e-7;
  const auto plus = SolveDirect(fb, c->Actuated() + Eigen::Vector2d(h, 0), AssemblyMode(*c));
  const auto minus = SolveDirect(fb, c->Actuated() - Eigen::Vector2d(h, 0), AssemblyMode(*c));
  ASSERT_TRUE(plus && minus);
  const Eigen::Vector2d dp = (EndEffectorPosition(fb, *plus) - EndEffectorPosition(fb, *minus)) / (2 * h);
  EXPECT_NEAR(MatrixA(fb, *c).row(0).dot(dp), fb.l1 * fb.l3 * std::sin(c->theta3 - c->theta1), kFiniteDiffTol);
}

TEST(FiveBarTest, SolutionCountsInsideOnTheBoundaryOutsideAndOnAParallelSingularity) {
  const FiveBar fb = Default();
  auto count_ik = [&](const Eigen::Vector2d& p) {
    int n = 0;
    for (const WorkingMode m : kWorkingModes) n += SolveInverse(fb, p, m).has_value() ? 1 : 0;
    return n;
  };
  EXPECT_EQ(count_ik({0.05, 0.2}), 4);   // inside: four working modes
  EXPECT_EQ(count_ik({0.05, 0.6}), 0);   // beyond l1 + l3 of both legs
  EXPECT_EQ(count_ik({-0.25, 0.0}), 0);  // leg 2 cannot reach (0.35 > 0.28)
  // On leg 1's outer circle |p - A1| = l1 + l3: both s1 solutions coincide (a serial singularity).
  const Eigen::Vector2d edge = 0.28 * Eigen::Vector2d(std::cos(1.2), std::sin(1.2));
  const auto e1 = SolveInverse(fb, edge, {1, 1});
  const auto e2 = SolveInverse(fb, edge, {-1, 1});
  ASSERT_TRUE(e1 && e2);
  EXPECT_NEAR(AngleDiff(e1->theta1, e2->theta1), 0.0, 1e-6);
  EXPECT_NEAR(DeterminantB(fb, *e1), 0.0, 1e-9);
  // Direct kinematics: two assembly modes inside, one double solution when |B1 B2| = l3 + l4, none beyond.
  EXPECT_TRUE(SolveDirect(fb, {1.5, 1.6}, 1) && SolveDirect(fb, {1.5, 1.6}, -1));
  // Symmetric pose with |B1 B2| = l3 + l4 = 0.32: B1 = (-0.11, y), B2 = (0.21, y) with |B1| = 0.12.
  const double t1 = std::acos(-0.11 / 0.12);
  const double t2 = std::acos(0.11 / 0.12);
  const auto s1 = SolveDirect(fb, {t1, t2}, 1);
  const auto s2 = SolveDirect(fb, {t1, t2}, -1);
  ASSERT_TRUE(s1 && s2);
  EXPECT_LT((EndEffectorPosition(fb, *s1) - EndEffectorPosition(fb, *s2)).norm(), 1e-6);
  EXPECT_NEAR(DeterminantA(fb, *s1), 0.0, 1e-7);
  EXPECT_FALSE(Jacobian(fb, {t1, t2, 0.0, 0.0}).has_value());  // t3 = t4: det A = 0
  EXPECT_FALSE(SolveDirect(fb, {kPi, 0.0}, 1).has_value());    // |B1 B2| = 0.34 > 0.32
}

TEST(FiveBarTest, ParallelSingularityIsAlignedDistalLinksAndSerialIsAStretchedOrFoldedLeg) {
  const FiveBar fb = Default();
  // Distal links aligned (t4 = t3 or t3 + pi): det A = 0 and index_a = 0.
  FiveBarConfig c{0.7, 2.0, 0.4, 0.4};
  EXPECT_NEAR(DeterminantA(fb, c), 0.0, 1e-15);
  EXPECT_NEAR(IndexA(c), 0.0, 1e-15);
  c.theta4 = 0.4 + kPi;
  EXPECT_NEAR(IndexA(c), 0.0, 1e-15);
  // Leg 1 stretched (t3 = t1) or leg 2 folded (t4 = t2 + pi): det B = 0 and index_b = 0.
  EXPECT_NEAR(DeterminantB(fb, {0.7, 2.0, 0.7, 1.0}), 0.0, 1e-15);
  EXPECT_NEAR(IndexB({0.7, 2.0, 1.1, 2.0 + kPi}), 0.0, 1e-15);
  EXPECT_NEAR(IndexA({0.0, 0.0, 0.0, kPi / 2}), 1.0, 1e-15);
  EXPECT_NEAR(IndexB({0.0, 0.0, kPi / 2, -kPi / 2}), 1.0, 1e-15);
}

TEST(FiveBarTest, ModeSignsFollowSpec) {
  // Leg 1 bends left (t3 - t1 = +0.5), leg 2 right (t4 - t2 = -0.5), E left of the distal pair: s = (+, -).
  const FiveBarConfig c{1.0, 2.0, 1.5, 1.5 + 0.3};
  EXPECT_EQ(GetWorkingMode({1.0, 2.0, 1.5, 1.5}), (WorkingMode{1, -1}));
  EXPECT_EQ(AssemblyMode(c), 1);
  EXPECT_EQ(AssemblyMode({1.0, 2.0, 1.5, 1.2}), -1);
  EXPECT_EQ(WorkingModeIndex({1, 1}), 0);
  EXPECT_EQ(WorkingModeIndex({1, -1}), 1);
  EXPECT_EQ(WorkingModeIndex({-1, 1}), 2);
  EXPECT_EQ(WorkingModeIndex({-1, -1}), 3);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(WorkingModeIndex(kWorkingModes[i]), i);
}

TEST(FiveBarTest, JointLimitsBoundTheActuatedAngles) {
  FiveBar fb = Default();
  fb.limits[0] = {true, 0.0, 2.0};
  fb.limit_margin = 0.2;
  EXPECT_TRUE(WithinLimits(fb, {1.0, 3.0, 0, 0}));
  EXPECT_FALSE(WithinLimits(fb, {-0.1, 3.0, 0, 0}));
  EXPECT_NEAR(JointLimitIndex(fb, {1.9, 0, 0, 0}), 0.5, 1e-12);
}

// A point so far that |p|^2 overflows: no solution in any mode, never NaN angles.
TEST(FiveBarTest, InverseOfAPointAtOverflowingDistanceHasNoSolution) {
  for (const Eigen::Vector2d& p :
       {Eigen::Vector2d(1e155, 0.0), Eigen::Vector2d(0.0, 1e200), Eigen::Vector2d(1e308, 1e308)}) {
    for (const WorkingMode& m : kWorkingModes) EXPECT_FALSE(SolveInverse(Default(), p, m).has_value()) << p.transpose();
  }
}

// Each fault names its parameter (the link of a length, the joint of a limit) and says the value.
TEST(FiveBarTest, ValidateRejectsEachInvalidField) {
  EXPECT_FALSE(Validate(Default()).has_value());
  for (int i = 0; i < 5; ++i) {
    FiveBar fb = Default();
    double* field[] = {&fb.l0, &fb.l1, &fb.l2, &fb.l3, &fb.l4};
    *field[i] = -0.05;
    const auto e = Validate(fb);
    ASSERT_TRUE(e.has_value()) << i;
    EXPECT_EQ(e->id, ParamId::kLength) << e->what;
    EXPECT_EQ(e->index, i) << e->what;
    EXPECT_NE(e->what.find("-0.05"), std::string::npos) << e->what;
    EXPECT_THROW(ValidateOrThrow(fb), std::invalid_argument);
  }
  FiveBar huge = Default();
  huge.l4 = 11.0;
  ASSERT_TRUE(Validate(huge).has_value());
  EXPECT_EQ(Validate(huge)->index, 4);
  EXPECT_EQ(Validate(huge)->what, "must be > 0 and at most 10 [m], got 11");
  FiveBar far = Default();
  far.l0 = 1.0;  // the proximal links reach at most 0.24 towards each other; the distal links span 0.32
  ASSERT_TRUE(Validate(far).has_value());
  EXPECT_EQ(Validate(far)->id, ParamId::kLength);
  EXPECT_EQ(Validate(far)->index, -1);  // the lengths together
  EXPECT_NE(Validate(far)->what.find("cannot assemble"), std::string::npos);
  FiveBar uneven = Default();
  uneven.l3 = 0.9;  // |l3 - l4| = 0.74 > l0 + l1 + l2 = 0.34
  ASSERT_TRUE(Validate(uneven).has_value());
  EXPECT_NE(Validate(uneven)->what.find("cannot assemble"), std::string::npos);
  FiveBar lim = Default();
  lim.limits[1] = {true, 0.5, 0.5};
  ASSERT_TRUE(Validate(lim).has_value());
  EXPECT_EQ(Validate(lim)->id, ParamId::kJointLimit);
  EXPECT_EQ(Validate(lim)->index, 1);
  FiveBar margin = Default();
  margin.limit_margin = -1;
  ASSERT_TRUE(Validate(margin).has_value());
  EXPECT_EQ(Validate(margin)->id, ParamId::kLimitMargin);
}

}  // namespace
}  // namespace kinhaptics::mechanisms
