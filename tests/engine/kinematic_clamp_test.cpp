// Tests engine/kinematic_clamp: the kinematic behaviour's feasible set and its god-object clamp.
#include "kinematic_clamp.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::engine::internal {
namespace {

// Positions rebuilt from the inverse kinematics: a few ulps of 0.3 m.
constexpr double kPosTol = 1e-12;

SimulationParams Serial() {
  SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kSerial);
  return p;
}

SimulationParams FiveBar() {
  SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kFiveBar);
  return p;
}

TEST(KinematicClampTest, FeasiblePointsRoundTripThroughTheInverseKinematics) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  for (const SimulationParams& p : {Serial(), FiveBar()}) {
    for (const Mode& mode : {Mode{1, {1, 1}, 1}, Mode{-1, {-1, 1}, -1}}) {
      int solved = 0;
      for (int i = 0; i < 2000; ++i) {
        const Eigen::Vector2d e(u(rng), u(rng) + 0.1);
        // The reference is the configuration itself (no jump): solve once without, then with, a reference.
        Eigen::Vector4d ref = Eigen::Vector4d::Zero();
        if (kinhaptics::engine::Kind(p) == MechanismKind::kSerial) {
          const auto q =
              mechanisms::SolveInverse(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), e, mode.posture);
          if (!q) continue;
          ref << q->x(), q->y(), 0, 0;
        } else {
          const auto c =
              mechanisms::SolveInverse(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage), e, mode.working);
          if (!c) continue;
          ref << c->theta1, c->theta2, c->theta3, c->theta4;
          if (mode.assembly * std::sin(c->theta4 - c->theta3) < kAssemblyMargin) {
            EXPECT_FALSE(SolveFeasible(p, mode, e, ref).has_value());
            continue;
          }
        }
        const auto q = SolveFeasible(p, mode, e, ref);
        ASSERT_TRUE(q.has_value());
        EXPECT_LT((EndEffector(p, *q) - e).norm(), kPosTol);
        ++solved;
      }
      EXPECT_GT(solved, 10) << ToString(kinhaptics::engine::Kind(p)) << " posture " << mode.posture << " assembly "
                            << mode.assembly;
    }
  }
}

TEST(KinematicClampTest, RefusesAJointJumpAcrossTheWorkspace) {
  const SimulationParams p = Serial();
  const Mode mode;
  const auto ik =
      mechanisms::SolveInverse(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), {0.2, 0.1}, mode.posture);
  ASSERT_TRUE(ik.has_value());
  const auto q0 = SolveFeasible(p, mode, {0.2, 0.1}, Eigen::Vector4d(ik->x(), ik->y(), 0, 0));
  ASSERT_TRUE(q0.has_value());
  // The mirror point needs theta1 to turn by about pi: not in one step.
  EXPECT_FALSE(SolveFeasible(p, mode, {-0.2, -0.1}, *q0).has_value());
}

TEST(KinematicClampTest, StopsOnAJointLimitAtTheClosestPointOfTheWall) {
  SimulationParams p = Serial();
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, 0.2, 1.2};
  const Mode mode;
  const Eigen::Vector4d q_now(1.15, 1.0, 0, 0);
  const Eigen::Vector2d e_now = EndEffector(p, q_now);
  // A target 1 cm beyond the stop on theta1, reached in one jump.
  const Eigen::Vector4d q_far(1.3, 1.1, 0, 0);
  const Eigen::Vector2d target = EndEffector(p, q_far);
  const ClampResult r = ClampToward(p, mode, q_now, e_now, target);
  EXPECT_TRUE(r.clamped);
  EXPECT_NEAR(r.q[0], 1.2, 1e-9);
  EXPECT_LT((EndEffector(p, r.q) - r.p_WE).norm(), kPosTol);
  // Closest point of the wall: E on the circle about S(1.2) of radius l2, facing the target.
  double best = 1e9;
  for (int i = 0; i <= 20000; ++i) {
    const double t2 = 1e-4 * i;  // the posture +1 half of the circle
    best = std::min(best, (EndEffector(p, Eigen::Vector4d(1.2, t2, 0, 0)) - target).norm());
  }
  EXPECT_LE((r.p_WE - target).norm(), best + 1e-6);
  EXPECT_EQ(OnStop(p, r.q, 1e-9), Eigen::Vector2i(1, 0));
  // And the lower stop, from the other side.
  const Eigen::Vector4d q_low(0.25, 1.0, 0, 0);
  const ClampResult low =
      ClampToward(p, mode, q_low, EndEffector(p, q_low), EndEffector(p, Eigen::Vector4d(0.1, 1.0, 0, 0)));
  EXPECT_NEAR(low.q[0], 0.2, 1e-9);
  EXPECT_EQ(OnStop(p, low.q, 1e-9), Eigen::Vector2i(-1, 0));
}

TEST(KinematicClampTest, StopsAtTheCornerOfTwoStops) {
  SimulationParams p = FiveBar();
  const Mode mode;
  const auto c =
      mechanisms::SolveInverse(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage), {0.05, 0.2}, mode.working);
  ASSERT_TRUE(c.has_value());
  const Eigen::Vector4d q_now(c->theta1, c->theta2, c->theta3, c->theta4);
  std::get<kinhaptics::mechanisms::FiveBar>(p.linkage).limits[0] = {true, c->theta1 - 0.05, c->theta1 + 0.05};
  std::get<kinhaptics::mechanisms::FiveBar>(p.linkage).limits[1] = {true, c->theta2 - 0.05, c->theta2 + 0.05};
  const Eigen::Vector2d e_now = EndEffector(p, q_now);
  // Far outside the little quadrilateral the stops leave, in every direction: E ends on a stop or a corner.
  for (int k = 0; k < 16; ++k) {
    const double a = 2.0 * M_PI * k / 16;
    const Eigen::Vector2d target = e_now + 0.05 * Eigen::Vector2d(std::cos(a), std::sin(a));
    const ClampResult r = ClampToward(p, mode, q_now, e_now, target);
    EXPECT_TRUE(r.clamped);
    EXPECT_TRUE(OnStop(p, r.q, 1e-9).any()) << k;
    EXPECT_LT((EndEffector(p, r.q) - r.p_WE).norm(), kPosTol);
    EXPECT_LT((r.p_WE - target).norm(), (e_now - target).norm());  // it got closer
  }
}

TEST(KinematicClampTest, ClampsToTheOuterReachCircle) {
  const SimulationParams p = Serial();
  const Mode mode;
  const Eigen::Vector4d q_now(0.5, 0.2, 0, 0);
  const Eigen::Vector2d e_now = EndEffector(p, q_now);
  const Eigen::Vector2d target = 1.2 * e_now;  // beyond l1 + l2
  const ClampResult r = ClampToward(p, mode, q_now, e_now, target);
  EXPECT_TRUE(r.clamped);
  EXPECT_NEAR(r.p_WE.norm(),
              std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).l1 +
                  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).l2,
              1e-9);
  EXPECT_LT((r.p_WE.normalized() - target.normalized()).norm(), 1e-9);
}

TEST(KinematicClampTest, SlidesAlongTheParallelSingularityWithoutCrossingIt) {
  const SimulationParams p = FiveBar();
  const Mode mode;  // (+,+), assembly +1
  // Just on the feasible side of the singularity near (-0.105, 0.125) on the default geometry.
  Eigen::Vector2d e(-0.09, 0.125);
  const auto c = mechanisms::SolveInverse(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage), e, mode.working);
  ASSERT_TRUE(c.has_value());
  Eigen::Vector4d q(c->theta1, c->theta2, c->theta3, c->theta4);
  ASSERT_GT(std::sin(q[3] - q[2]), kAssemblyMargin);
  for (int i = 0; i < 200; ++i) {
    const ClampResult r = ClampToward(p, mode, q, e, e + Eigen::Vector2d(-1e-3, 2e-4));
    ASSERT_GE(std::sin(r.q[3] - r.q[2]), kAssemblyMargin * (1 - 1e-9));
    q = r.q;
    e = r.p_WE;
  }
  EXPECT_LT(std::sin(q[3] - q[2]), 1e-3);  // it reached the singularity and stayed on its side
}

TEST(KinematicClampTest, ProjectsATargetBeyondTheParallelSingularityOntoItsWall) {
  const SimulationParams p = FiveBar();
  const Mode mode;
  const Eigen::Vector2d e(-0.09, 0.125);
  const auto c = mechanisms::SolveInverse(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage), e, mode.working);
  ASSERT_TRUE(c.has_value());
  const Eigen::Vector4d q(c->theta1, c->theta2, c->theta3, c->theta4);
  const Eigen::Vector2d target(-0.13, 0.13);  // across the wall (near x = -0.105)
  const ClampResult r = ClampToward(p, mode, q, e, target);
  ASSERT_TRUE(r.clamped);
  const double s = std::sin(r.q[3] - r.q[2]);
  EXPECT_GE(s, kAssemblyMargin);
  EXPECT_LT(s, 1.01 * kAssemblyMargin);  // on the wall
  // The closest point of the wall: the target lies along the wall's normal (the margin's gradient) from it.
  auto margin = [&](const Eigen::Vector2d& x) {
    const auto k = mechanisms::SolveInverse(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage), x, mode.working);
    return std::sin(k->theta4 - k->theta3);
  };
  const double h = 1e-7;
  const Eigen::Vector2d grad(
      (margin(r.p_WE + Eigen::Vector2d(h, 0)) - margin(r.p_WE - Eigen::Vector2d(h, 0))) / (2 * h),
      (margin(r.p_WE + Eigen::Vector2d(0, h)) - margin(r.p_WE - Eigen::Vector2d(0, h))) / (2 * h));
  const Eigen::Vector2d d = target - r.p_WE;
  EXPECT_LT(std::abs(d.x() * grad.y() - d.y() * grad.x()) / (d.norm() * grad.norm()), 0.02);
  EXPECT_LT(d.dot(grad), 0.0);  // the target is on the far side
}

}  // namespace
}  // namespace kinhaptics::engine::internal
