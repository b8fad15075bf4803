// Tests engine/multibody_model: Bullet's btMultiBody models against the analytic kinematics of mechanisms/.
#include "multibody_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::engine::internal {
namespace {

// Static torques: Bullet's exact MLCP solution of a held linkage against J^T F, relative (the bar).
constexpr double kTorqueRelTol = 1e-3;

SimulationParams Serial() {
  SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kSerial);
  p.behaviour = Behaviour::kDynamic;
  return p;
}

SimulationParams FiveBar() {
  SimulationParams p = Serial();
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kFiveBar);
  return p;
}

Eigen::Vector4d FiveBarPose(const SimulationParams& p, const Eigen::Vector2d& q, int assembly) {
  const auto c = mechanisms::SolveDirect(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage), q, assembly);
  EXPECT_TRUE(c.has_value());
  return {c->theta1, c->theta2, c->theta3, c->theta4};
}

// The distance between the two legs' ends E (five-bar, absolute angles q); 0 for the serial arm [m].
double LoopGap(const SimulationParams& p, const Eigen::Vector4d& q) {
  const auto* fb = std::get_if<kinhaptics::mechanisms::FiveBar>(&p.linkage);
  if (fb == nullptr) return 0.0;
  const Eigen::Vector2d e1 = fb->l1 * Eigen::Vector2d(std::cos(q[0]), std::sin(q[0])) +
                             fb->l3 * Eigen::Vector2d(std::cos(q[2]), std::sin(q[2]));
  const Eigen::Vector2d e2 = Eigen::Vector2d(fb->l0, 0) + fb->l2 * Eigen::Vector2d(std::cos(q[1]), std::sin(q[1])) +
                             fb->l4 * Eigen::Vector2d(std::cos(q[3]), std::sin(q[3]));
  return (e1 - e2).norm();
}

TEST(MultibodyModelTest, SetStateRoundTripsTheSpecAngles) {
  const SimulationParams p = FiveBar();
  MultibodyModel m(p);
  const Eigen::Vector4d q = FiveBarPose(p, {1.9, 1.2}, 1);
  m.SetState(q);
  const MultibodyState s = m.State();
  EXPECT_LT((s.q - q).norm(), 1e-15);
  EXPECT_EQ(s.q_dot, Eigen::Vector4d::Zero());
}

TEST(MultibodyModelTest, SerialStaticJointTorquesEqualJacobianTransposeForce) {
  const SimulationParams p = Serial();
  MultibodyModel m(p);
  m.SetHold(true);
  const Eigen::Vector2d forces[] = {{1.0, 0.0}, {0.0, -2.0}, {0.7, 1.3}};
  const Eigen::Vector2d poses[] = {{0.3, 1.2}, {-1.0, -0.6}, {2.5, 2.0}};
  for (const auto& q : poses) {
    for (const auto& f : forces) {
      m.SetState({q[0], q[1], 0, 0});
      for (int i = 0; i < 5; ++i) m.Step(f);
      const Eigen::Vector2d expected =
          mechanisms::Jacobian(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), q).transpose() * f;
      const Eigen::Vector2d got = m.HoldLoad();
      EXPECT_LT((got - expected).norm(), kTorqueRelTol * expected.norm())
          << got.transpose() << " vs " << expected.transpose();
    }
  }
}

TEST(MultibodyModelTest, FiveBarStaticJointTorquesEqualJacobianTransposeForce) {
  const SimulationParams p = FiveBar();
  MultibodyModel m(p);
  m.SetHold(true);
  const Eigen::Vector2d forces[] = {{1.0, 0.0}, {0.0, -2.0}, {0.7, 1.3}};
  const Eigen::Vector2d actuated[] = {{1.9, 1.2}, {2.3, 0.5}, {1.6, 1.5}};
  for (int assembly : {1, -1}) {
    for (const auto& qa : actuated) {
      const Eigen::Vector4d q = FiveBarPose(p, qa, assembly);
      const mechanisms::FiveBarConfig c{q[0], q[1], q[2], q[3]};
      const auto j = mechanisms::Jacobian(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage), c);
      ASSERT_TRUE(j.has_value());
      for (const auto& f : forces) {
        m.SetState(q);
        for (int i = 0; i < 5; ++i) m.Step(f);
        const Eigen::Vector2d expected = j->transpose() * f;
        const Eigen::Vector2d got = m.HoldLoad();
        EXPECT_LT((got - expected).norm(), kTorqueRelTol * expected.norm())
            << "assembly " << assembly << " q " << qa.transpose() << ": " << got.transpose() << " vs "
            << expected.transpose();
      }
    }
  }
}

TEST(MultibodyModelTest, JointDrivenIntoItsLimitStopsThere) {
  SimulationParams p = Serial();
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, -0.5, 0.5};
  MultibodyModel m(p);
  m.SetState({0.0, 1.5, 0, 0});
  // A constant torque-like push at the tip: the joint accelerates into its upper stop.
  const Eigen::Vector2d f(-2.0, 0.0);
  double max_q = -1e9, rate_at_hit = 0;
  bool hit = false;
  for (int i = 0; i < 2000; ++i) {
    const double rate = m.State().q_dot[0];
    m.Step(f);
    const double q = m.State().q[0];
    if (!hit && q >= 0.5 - 1e-3) {
      hit = true;
      rate_at_hit = std::abs(rate);
    }
    max_q = std::max(max_q, q);
  }
  ASSERT_TRUE(hit);
  // Overshoot at most |q_dot| dt plus a small tolerance (the Baumgarte correction of one step).
  constexpr double kOvershootTol = 1e-4;  // [rad]
  EXPECT_LE(max_q - 0.5, rate_at_hit * p.dt + kOvershootTol);
  // A static push penetrates less than 1e-6 rad.
  EXPECT_LT(std::abs(m.State().q[0] - 0.5), 1e-6);
  EXPECT_TRUE(m.AtLimit());
  // The upper stop pushes the joint down (its torque is read from the impulses / dt), the other has none.
  EXPECT_LT(m.LimitTorque()[0], 0.0);
  EXPECT_EQ(m.LimitTorque()[1], 0.0);
}

TEST(MultibodyModelTest, PassiveDampedLinkageNeverGainsEnergy) {
  SimulationParams serial_coulomb = Serial(), fivebar_coulomb = FiveBar();
  serial_coulomb.physics.joint_friction = fivebar_coulomb.physics.joint_friction = 2e-4;
  for (const SimulationParams& p : {Serial(), FiveBar(), serial_coulomb, fivebar_coulomb}) {
    MultibodyModel m(p);
    m.SetState(kinhaptics::engine::Kind(p) == MechanismKind::kSerial ? Eigen::Vector4d(0.3, 1.2, 0, 0)
                                                                     : FiveBarPose(p, {1.9, 1.2}, 1));
    for (int i = 0; i < 30; ++i) m.Step({1.5, 1.0});  // a kick
    double e_prev = m.KineticEnergy();
    ASSERT_GT(e_prev, 1e-4);
    const double links_mass = p.physics.mass[0] + p.physics.mass[1] + p.physics.mass[2] + p.physics.mass[3];
    for (int i = 0; i < 3000; ++i) {
      // The five-bar's loop closure is stabilised (Baumgarte, ERP 0.2): a loop gap g at the start of a step
      // is closed at the speed ERP g / dt, which is energy the passive linkage did not have, at most the
      // links' whole mass at that speed. It is what a stop-and-slip of the Coulomb friction leaves at rest
      // (a gap of ~1e-10 m, 1e-17 J); the passive dynamics itself may add nothing.
      const double gap = LoopGap(p, m.State().q);
      const double closing = 0.2 * gap / p.dt;
      m.Step({0, 0});
      const double e = m.KineticEnergy();
      // Relative: rounding of the energy's own arithmetic; absolute: rounding of rates of ~1e-12 rad/s at rest
      // (1e-20 J) and the closing of the gap.
      ASSERT_LE(e, e_prev * (1 + 1e-12) + 1e-20 + 0.5 * links_mass * closing * closing)
          << ToString(kinhaptics::engine::Kind(p)) << " step " << i << " gap " << gap;
      e_prev = e;
    }
  }
}

// Coulomb friction F at every joint of the five-bar, E included: while the linkage coasts after a kick, the
// kinetic energy it loses is the friction's work, F times the sum over the five joints of the relative
// rotation, |d(t1)| + |d(t2)| + |d(t3 - t1)| + |d(t4 - t2)| + |d(t4 - t3)| (no damping, no force).
TEST(MultibodyModelTest, FiveBarCoulombFrictionWorksAtAllFiveJointsIncludingE) {
  SimulationParams p = FiveBar();
  p.physics.joint_damping = 0.0;
  p.physics.joint_friction = 2e-4;
  MultibodyModel m(p);
  m.SetState(FiveBarPose(p, {1.9, 1.2}, 1));
  for (int i = 0; i < 30; ++i) m.Step({1.5, 1.0});  // a kick
  const double e0 = m.KineticEnergy();
  ASSERT_GT(e0, 1e-4);
  double work_five = 0, work_at_e = 0;
  Eigen::Vector4d w_prev = m.State().q_dot;
  double e_end = e0;
  for (int i = 0; i < 200; ++i) {
    m.Step({0, 0});
    const Eigen::Vector4d w = m.State().q_dot;
    const Eigen::Vector4d mid = 0.5 * (w + w_prev);  // the step's mean rates (trapezoid)
    const double at_e = std::abs(mid[3] - mid[2]);
    work_five += p.physics.joint_friction * p.dt *
                 (std::abs(mid[0]) + std::abs(mid[1]) + std::abs(mid[2] - mid[0]) + std::abs(mid[3] - mid[1]) + at_e);
    work_at_e += p.physics.joint_friction * p.dt * at_e;
    w_prev = w;
    e_end = m.KineticEnergy();
  }
  const double lost = e0 - e_end;
  ASSERT_GT(lost, 0.0);
  // The joint at E does a real share of the work, so that leaving it out would show.
  EXPECT_GT(work_at_e, 0.1 * work_five);
  EXPECT_NEAR(lost, work_five, 0.02 * work_five) << "without E: " << work_five - work_at_e;
}

// The linkages with a stop on each actuated joint 0.05 rad either side of q (the pushes below reach them)
// and Coulomb friction motors on the joints: every kind of multibody constraint the model makes.
SimulationParams WithStopsAndFriction(SimulationParams p, const Eigen::Vector2d& q) {
  auto& limits = mechanisms::Limits(p.linkage);
  for (int i = 0; i < 2; ++i) limits[i] = {true, q[i] - 0.05, q[i] + 0.05};
  p.physics.joint_friction = 2e-4;
  return p;
}

// A force at the tip that turns around a circle, 1.5 N, one turn a second.
Eigen::Vector2d Push(int i) { return 1.5 * Eigen::Vector2d(std::cos(2e-3 * M_PI * i), std::sin(2e-3 * M_PI * i)); }

// Without obstacles nothing can collide: the step runs neither Bullet's broadphase nor its narrowphase.
TEST(MultibodyModelTest, StepWithoutObstaclesDoesNoCollisionWork) {
  const Eigen::Vector4d five_bar_q = FiveBarPose(FiveBar(), {1.9, 1.2}, 1);
  for (const auto& [p, q] : {std::pair{Serial(), Eigen::Vector4d(0.3, 1.2, 0, 0)}, std::pair{FiveBar(), five_bar_q},
                             std::pair{WithStopsAndFriction(Serial(), {0.3, 1.2}), Eigen::Vector4d(0.3, 1.2, 0, 0)},
                             std::pair{WithStopsAndFriction(FiveBar(), {1.9, 1.2}), five_bar_q}}) {
    MultibodyModel m(p);
    m.SetState(q);
    const long before = m.CollisionPasses();
    bool at_limit = false;
    for (int i = 0; i < 1000; ++i) {
      m.Step(Push(i));
      at_limit = at_limit || m.AtLimit();
    }
    EXPECT_EQ(m.CollisionPasses(), before) << ToString(kinhaptics::engine::Kind(p));
    // The steps did constrained work (stops, when there are some) and moved the linkage.
    EXPECT_EQ(at_limit, mechanisms::Limits(p.linkage)[0].enabled) << ToString(kinhaptics::engine::Kind(p));
    EXPECT_GT((m.State().q - q).norm(), 0.01);
  }
}

// With an obstacle the collision detection runs on every step: one broadphase pass, one pair dispatch.
TEST(MultibodyModelTest, StepWithAnObstacleRunsCollisionDetection) {
  for (SimulationParams p : {Serial(), FiveBar()}) {
    p.obstacles.count = 1;
    p.obstacles.discs[0] = {{0.6, 0.6}, 0.05};
    MultibodyModel m(p);
    const long before = m.CollisionPasses();
    for (int i = 0; i < 500; ++i) m.Step(Push(i));
    EXPECT_EQ(m.CollisionPasses() - before, 2 * 500) << ToString(kinhaptics::engine::Kind(p));
  }
}

// The step that skips collision detection is Bullet's whole pipeline to the last bit: the same joint
// positions, rates and stop impulses, step after step, through the stops, the friction and the loop closure.
TEST(MultibodyModelTest, ContactFreeStepIsBulletsWholeStepToTheBit) {
  const Eigen::Vector4d five_bar_q = FiveBarPose(FiveBar(), {1.9, 1.2}, 1);
  for (const auto& [p, q] : {std::pair{Serial(), Eigen::Vector4d(0.3, 1.2, 0, 0)}, std::pair{FiveBar(), five_bar_q},
                             std::pair{WithStopsAndFriction(Serial(), {0.3, 1.2}), Eigen::Vector4d(0.3, 1.2, 0, 0)},
                             std::pair{WithStopsAndFriction(FiveBar(), {1.9, 1.2}), five_bar_q}}) {
    MultibodyModel fast(p), whole(p);
    whole.SetCollisionDetectionAlways(true);
    fast.SetState(q);
    whole.SetState(q);
    const long passes = whole.CollisionPasses();
    for (int i = 0; i < 3000; ++i) {
      fast.Step(Push(i));
      whole.Step(Push(i));
      const MultibodyState a = fast.State(), b = whole.State();
      ASSERT_EQ(a.q, b.q) << ToString(kinhaptics::engine::Kind(p)) << " step " << i;
      ASSERT_EQ(a.q_dot, b.q_dot) << ToString(kinhaptics::engine::Kind(p)) << " step " << i;
      ASSERT_EQ(fast.LimitTorque(), whole.LimitTorque()) << ToString(kinhaptics::engine::Kind(p)) << " step " << i;
      ASSERT_EQ(fast.FrictionTorque(), whole.FrictionTorque())
          << ToString(kinhaptics::engine::Kind(p)) << " step " << i;
    }
    EXPECT_EQ(whole.CollisionPasses() - passes, 2 * 3000);  // the reference did run the whole pipeline
    EXPECT_EQ(fast.SolverFallbacks(), whole.SolverFallbacks());
  }
}

}  // namespace
}  // namespace kinhaptics::engine::internal
