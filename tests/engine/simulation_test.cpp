// Tests engine/simulation: the coupled step in both behaviours (stops, tracking, singularities, loop closure,
// determinism, parameters, allocation-free steps).
#include "kinhaptics/engine/simulation.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <new>
#include <stdexcept>
#include <vector>

#include "alloc_counter.h"  // counts every operator new of this binary (the engine's Step must not call it)
#include "drag.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "multibody_model.h"
#include "simulation_internal.h"

namespace kinhaptics::engine {
namespace {

using test::Drag;

SimulationParams Params(MechanismKind kind, Behaviour behaviour) {
  SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(kind);
  p.behaviour = behaviour;
  return p;
}

TEST(SimulationTest, ValidateNamesEachInvalidField) {
  struct Case {
    const char* field;
    std::function<void(SimulationParams&)> spoil;
  };
  const std::vector<Case> cases = {
      {"link length 0 ", [](SimulationParams& p) { std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).l1 = -1; }},
      {"link length 3 ",
       [](SimulationParams& p) {
         p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kFiveBar);
         std::get<kinhaptics::mechanisms::FiveBar>(p.linkage).l3 = 0;
       }},
      {"link mass 1 ", [](SimulationParams& p) { p.physics.mass[1] = 0; }},
      {"link mass 3 ",
       [](SimulationParams& p) {
         p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kFiveBar);
         p.physics.mass[3] = NAN;
       }},
      {"joint damping ", [](SimulationParams& p) { p.physics.joint_damping = -0.1; }},
      {"joint friction ", [](SimulationParams& p) { p.physics.joint_friction = INFINITY; }},
      {"coupler stiffness ", [](SimulationParams& p) { p.coupler.stiffness = 0; }},
      {"coupler damping ", [](SimulationParams& p) { p.coupler.damping = -1; }},
      {"friction c ", [](SimulationParams& p) { p.friction.c = -1; }},
      {"friction f2 needs 0 <= f2 < f1 <= 1", [](SimulationParams& p) { p.friction.f2 = 0.9; }},
      {"friction anchor stiffness ", [](SimulationParams& p) { p.friction_stiffness = 0; }},
      {"time step ", [](SimulationParams& p) { p.dt = 0; }},
      {"time step must be in [1e-5", [](SimulationParams& p) { p.dt = 1e-8; }},  // a run that would never get anywhere
      {"joint damping 0.5",
       [](SimulationParams& p) {
         p.behaviour = Behaviour::kDynamic;
         p.physics.joint_damping = 0.5;
       }},
      {"joint limit 0 ",
       [](SimulationParams& p) {
         std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, 1.0, -1.0};
       }},
      {"behaviour ", [](SimulationParams& p) { p.behaviour = static_cast<Behaviour>(7); }},
      {"coupler stiffness 100000",
       [](SimulationParams& p) {
         p.behaviour = Behaviour::kDynamic;
         p.coupler.stiffness = 1e5;
       }},
      {"with the coupler's damping 30 ",
       [](SimulationParams& p) {
         p.behaviour = Behaviour::kDynamic;
         p.coupler.damping = 30;
       }},
  };
  EXPECT_FALSE(Validate(SimulationParams{}).has_value());
  SimulationParams stiff;
  stiff.coupler.stiffness = 1e5;  // the kinematic E is massless: any stiffness is the device's business
  EXPECT_FALSE(Validate(stiff).has_value());
  SimulationParams damped;
  damped.physics.joint_damping = 0.5;  // no links integrated in the kinematic behaviour: allowed there
  EXPECT_FALSE(Validate(damped).has_value());
  damped.behaviour = Behaviour::kDynamic;
  damped.physics.joint_damping = 0.18;  // just under 2 I / dt = 0.1875 for the default serial links
  EXPECT_FALSE(Validate(damped).has_value());
  for (const Case& c : cases) {
    SimulationParams p;
    c.spoil(p);
    const auto e = Validate(p);
    ASSERT_TRUE(e.has_value()) << c.field;
    EXPECT_NE(kinhaptics::mechanisms::ToString(*e).find(c.field), std::string::npos)
        << kinhaptics::mechanisms::ToString(*e);
    EXPECT_THROW(Simulation sim(p), std::invalid_argument) << c.field;
  }
}

TEST(SimulationTest, ParsesAndPrintsItsEnums) {
  EXPECT_EQ(ParseMechanismKind(ToString(MechanismKind::kFiveBar)), MechanismKind::kFiveBar);
  EXPECT_EQ(ParseMechanismKind(ToString(MechanismKind::kSerial)), MechanismKind::kSerial);
  EXPECT_EQ(ParseBehaviour(ToString(Behaviour::kDynamic)), Behaviour::kDynamic);
  EXPECT_EQ(ParseBehaviour(ToString(Behaviour::kKinematic)), Behaviour::kKinematic);
  EXPECT_FALSE(ParseMechanismKind("delta").has_value());
  EXPECT_FALSE(ParseBehaviour("").has_value());
}

TEST(SimulationTest, StartPoseIsInTheAskedModeAndAtRest) {
  for (auto kind : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    for (const Mode& mode : {Mode{1, {1, 1}, 1}, Mode{-1, {-1, 1}, 1}, Mode{1, {1, -1}, -1}}) {
      if (kind == MechanismKind::kSerial && mode.working.s1 < 0) continue;
      Simulation sim(Params(kind, Behaviour::kKinematic), mode);
      const StepOutput& s = sim.state();
      if (kind == MechanismKind::kSerial) {
        EXPECT_EQ(s.mode.posture, mode.posture);
        EXPECT_GT(s.index_j, 0.9);  // the start is far from the singularities
      } else {
        EXPECT_EQ(s.mode.working, mode.working);
        EXPECT_EQ(s.mode.assembly, mode.assembly);
        EXPECT_GT(s.definers.composed, 0.3);
      }
      EXPECT_EQ(s.v_WE, Eigen::Vector2d::Zero());
      EXPECT_EQ(s.ForceOnProxy(), Eigen::Vector2d::Zero());
    }
  }
}

// Starting at a point is a Reset there, bit for bit, over later steps too; an unreachable point starts at
// the documented start pose.
TEST(SimulationTest, StartingAtAPointIsTheResetThere) {
  for (auto kind : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    for (auto behaviour : {Behaviour::kKinematic, Behaviour::kDynamic}) {
      const SimulationParams p = Params(kind, behaviour);
      const Mode mode{1, {1, 1}, 1};
      Simulation reset(p, mode);
      const Eigen::Vector2d start = reset.state().p_WE + Eigen::Vector2d(0.012, -0.007);
      ASSERT_TRUE(reset.Reset(start, mode));
      Simulation at(p, mode, start);
      EXPECT_EQ(at.state().q, reset.state().q);
      EXPECT_EQ(at.state().p_WE, reset.state().p_WE);
      EXPECT_LT((at.state().p_WE - start).norm(), 1e-12);
      for (int k = 0; k < 500; ++k) {
        const double t = 1e-3 * k;
        const StepInput in{start + 0.02 * Eigen::Vector2d(std::sin(5 * t), 1 - std::cos(5 * t)),
                           0.1 * Eigen::Vector2d(std::cos(5 * t), std::sin(5 * t)), true};
        ASSERT_EQ(at.Step(in).p_WE, reset.Step(in).p_WE) << "step " << k;
      }
      Simulation far(p, mode, Eigen::Vector2d(5.0, 5.0));
      EXPECT_EQ(far.state().q, Simulation(p, mode).state().q);
    }
  }
}

TEST(SimulationTest, KinematicEndEffectorFollowsAReachableProxyExactly) {
  for (auto kind : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    SimulationParams p = Params(kind, Behaviour::kKinematic);
    p.friction.c = 0;
    Simulation sim(p);
    const Eigen::Vector2d e0 = sim.state().p_WE;
    Drag(
        sim,
        [&](double t) { return Eigen::Vector2d(e0 + 0.01 * Eigen::Vector2d(std::sin(3 * t), 1 - std::cos(2 * t))); },
        2.0,
        [&](const StepInput& in, const StepOutput& out) {
          ASSERT_LT((out.p_WE - in.p_WProxy).norm(), 1e-12);
          ASSERT_FALSE(out.clamped);
          // E is massless and reaches the proxy: no coupler force at all.
          ASSERT_EQ(out.f_coupler_W, Eigen::Vector2d::Zero());
          ASSERT_LT((out.v_WE - in.v_WProxy).norm(), 1e-3);  // finite difference against the derivative
        });
    EXPECT_EQ(sim.state().mode, Mode{});
  }
}

// Drives joint 1 of a serial arm into its upper stop with the proxy; returns the trace of the push phase.
void CheckStopHoldsAndForceGrows(Behaviour behaviour) {
  SimulationParams p = Params(MechanismKind::kSerial, behaviour);
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, 0.2, 1.2};
  p.friction.c = 0;
  Simulation sim(p);
  ASSERT_TRUE(sim.ResetJoints({0.7, 1.0}));
  const Eigen::Vector2d e0 = sim.state().p_WE;
  // Turning joint 1 up moves E along the circle about the base; push E that way and well beyond the stop.
  const double r = e0.norm(), a0 = std::atan2(e0.y(), e0.x());
  const auto arc = [&](double t) {
    return Eigen::Vector2d(r * Eigen::Vector2d(std::cos(a0 + 0.3 * t), std::sin(a0 + 0.3 * t)));
  };
  double max_q = -1e9, max_rate = 0, prev_q = sim.state().q[0];
  std::vector<double> force_at, dist_at;
  Drag(sim, arc, 3.0, [&](const StepInput& in, const StepOutput& out) {
    max_q = std::max(max_q, out.q[0]);
    max_rate = std::max(max_rate, std::abs(out.q[0] - prev_q) / p.dt);
    prev_q = out.q[0];
    if (out.q[0] > 1.2 - 1e-3) {
      force_at.push_back(out.f_coupler_W.norm());
      dist_at.push_back((in.p_WProxy - out.p_WE).norm());
    }
  });
  // Overshoot at most |q_dot| dt plus a small tolerance (one step's Baumgarte correction).
  constexpr double kOvershootTol = 1e-4;  // [rad]
  EXPECT_LE(max_q - 1.2, max_rate * p.dt + kOvershootTol);
  EXPECT_TRUE(sim.state().at_limit);
  // Held still at the end (the proxy is 0.3 rad * 3 s past the start): penetration below 1e-6 rad.
  for (int i = 0; i < 500; ++i) {
    StepInput in;
    in.engaged = true;
    in.p_WProxy = arc(3.0);
    sim.Step(in);
  }
  EXPECT_LT(sim.state().q[0] - 1.2, 1e-6);
  EXPECT_GT(sim.state().q[0] - 1.2, -1e-6);
  // The coupler force then grows with the proxy's distance: K_c times it.
  ASSERT_GT(force_at.size(), 100u);
  for (std::size_t i = 50; i + 50 < force_at.size(); i += 50) {
    EXPECT_GT(force_at[i + 50], force_at[i]);
    EXPECT_GT(dist_at[i + 50], dist_at[i]);
  }
  EXPECT_NEAR(sim.state().f_coupler_W.norm(), p.coupler.stiffness * (arc(3.0) - sim.state().p_WE).norm(),
              1e-2 * sim.state().f_coupler_W.norm());
  EXPECT_GT(sim.state().f_coupler_W.norm(), 100.0);  // a wall: more than 100 N at 5 cm
  // The stop takes the coupler's torque on joint 1 (the torque it applies is opposite).
  EXPECT_LT(sim.state().limit_torque[0], 0.0);
}

TEST(SimulationTest, KinematicJointLimitIsAStopAndTheCouplerForceGrows) {
  CheckStopHoldsAndForceGrows(Behaviour::kKinematic);
}

TEST(SimulationTest, DynamicJointLimitIsAStopAndTheCouplerForceGrows) {
  CheckStopHoldsAndForceGrows(Behaviour::kDynamic);
}

// Drives theta1 of the five-bar into its upper stop: E pushed along dp/dtheta1 (theta2 still), then held.
void CheckFiveBarStopHolds(Behaviour behaviour) {
  SimulationParams p = Params(MechanismKind::kFiveBar, behaviour);
  p.friction.c = 0;
  Simulation probe(p);
  const double t1 = probe.state().q[0];
  std::get<kinhaptics::mechanisms::FiveBar>(p.linkage).limits[0] = {true, t1 - 0.5, t1 + 0.1};
  Simulation sim(p);
  ASSERT_TRUE(sim.ResetJoints(probe.state().q, probe.state().mode.assembly));
  ASSERT_LT(std::abs(sim.state().q[0] - t1), 1e-12);
  const StepOutput& s0 = sim.state();
  const auto j = mechanisms::Jacobian(std::get<kinhaptics::mechanisms::FiveBar>(p.linkage),
                                      {s0.q[0], s0.q[1], s0.theta3, s0.theta4});
  ASSERT_TRUE(j.has_value());
  const Eigen::Vector2d dir = j->col(0).normalized(), e0 = s0.p_WE;
  const auto path = [&](double t) { return Eigen::Vector2d(e0 + 0.04 * std::min(t, 1.0) * dir); };
  double max_q = -1e9, max_rate = 0, prev_q = s0.q[0];
  Drag(sim, path, 1.0, [&](const StepInput&, const StepOutput& out) {
    max_q = std::max(max_q, out.q[0]);
    max_rate = std::max(max_rate, std::abs(out.q[0] - prev_q) / p.dt);
    prev_q = out.q[0];
  });
  constexpr double kOvershootTol = 1e-4;  // [rad], one step's Baumgarte correction
  EXPECT_LE(max_q - (t1 + 0.1), max_rate * p.dt + kOvershootTol);
  const double f_before = sim.state().f_coupler_W.norm();
  Drag(
      sim, [&](double) { return path(1.0); }, 0.5);
  EXPECT_LT(std::abs(sim.state().q[0] - (t1 + 0.1)), 1e-6);
  EXPECT_TRUE(sim.state().at_limit);
  // Farther still: the force grows with the distance.
  Drag(
      sim, [&](double) { return Eigen::Vector2d(path(1.0) + 0.01 * dir); }, 0.5);
  EXPECT_LT(std::abs(sim.state().q[0] - (t1 + 0.1)), 1e-6);
  // At rest on the stop, theta2 free: the stop takes the whole coupler torque on theta1, none is left on theta2.
  const StepOutput& held = sim.state();
  EXPECT_NEAR(held.limit_torque[0], -held.joint_torque[0], 1e-3 * std::abs(held.joint_torque[0]));
  EXPECT_LT(std::abs(held.joint_torque[1]), 1e-3 * std::abs(held.joint_torque[0]));
  EXPECT_GT(sim.state().f_coupler_W.norm(), f_before + 0.5 * p.coupler.stiffness * 0.01);
}

TEST(SimulationTest, KinematicFiveBarStopHoldsTheActuatedJoint) { CheckFiveBarStopHolds(Behaviour::kKinematic); }
TEST(SimulationTest, DynamicFiveBarStopHoldsTheActuatedJoint) { CheckFiveBarStopHolds(Behaviour::kDynamic); }

TEST(SimulationTest, FiveBarLoopGapStaysUnderTenMicrometresOverATenSecondDrag) {
  SimulationParams p = Params(MechanismKind::kFiveBar, Behaviour::kDynamic);
  p.coupler.stiffness = 2000.0;
  Simulation sim(p);
  // A 7 cm circle around (0.05, 0.15), most of the (+,+) / +1 aspect of the default geometry, at 0.14 m/s.
  const Eigen::Vector2d c(0.05, 0.15);
  const double r = 0.07, w = 2.0;
  ASSERT_TRUE(sim.Reset(c + Eigen::Vector2d(r, 0), Mode{}));
  double max_gap = 0, max_force = 0, min_index_a = 1;
  Drag(
      sim, [&](double t) { return Eigen::Vector2d(c + r * Eigen::Vector2d(std::cos(w * t), std::sin(w * t))); }, 10.0,
      [&](const StepInput&, const StepOutput& out) {
        max_gap = std::max(max_gap, out.loop_gap);
        max_force = std::max(max_force, out.f_coupler_W.norm());
        min_index_a = std::min(min_index_a, out.index_a);
      });
  EXPECT_LT(max_gap, 10e-6);
  EXPECT_GT(max_force, 0.5);    // the drag really loads the loop
  EXPECT_LT(min_index_a, 0.4);  // and goes near the parallel singularity
  EXPECT_EQ(internal::GetMultibodyModel(sim)->SolverFallbacks(), 0);
  RecordProperty("max_loop_gap_um", std::to_string(max_gap * 1e6));
}

TEST(SimulationTest, DynamicEndEffectorTracksTheKinematicOneUnderASlowProxy) {
  for (auto kind : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    Simulation kin(Params(kind, Behaviour::kKinematic));
    Simulation dyn(Params(kind, Behaviour::kDynamic));
    const Eigen::Vector2d c = kin.state().p_WE;
    ASSERT_LT((dyn.state().p_WE - c).norm(), 1e-12);
    const auto path = [&](double t) {
      return Eigen::Vector2d(c + Eigen::Vector2d(0.03 * std::sin(0.5 * t), 0.02 * (1 - std::cos(0.7 * t))));
    };
    double worst = 0;
    for (int i = 1; i <= 4000; ++i) {
      const double t = i * 1e-3;
      StepInput in{path(t), (path(t + 5e-4) - path(t - 5e-4)) / 1e-3, true};
      const StepOutput& a = kin.Step(in);
      const StepOutput& b = dyn.Step(in);
      worst = std::max(worst, (a.p_WE - b.p_WE).norm());
    }
    EXPECT_LT(worst, 1e-3) << ToString(kind);
    RecordProperty(std::string("worst_tracking_mm_") + std::string(ToString(kind)), std::to_string(worst * 1e3));
  }
}

// A drag of the five-bar in working mode (+,+) across its parallel singularity: from the start pose to
// (0, 0.125) then to (-0.14, 0.125); sin(t4 - t3) changes sign near x = -0.105 (a map of the default geometry).
std::function<Eigen::Vector2d(double)> AcrossParallelSingularity(const Eigen::Vector2d& start) {
  return [start](double t) {
    const Eigen::Vector2d a(0.0, 0.125), b(-0.14, 0.125);
    if (t < 1.0) return Eigen::Vector2d(start + t * (a - start));
    return Eigen::Vector2d(a + std::min(1.0, (t - 1.0) / 1.5) * (b - a));
  };
}

TEST(SimulationTest, DynamicFiveBarTracksItsAssemblyModeThroughAParallelSingularity) {
  Simulation sim(Params(MechanismKind::kFiveBar, Behaviour::kDynamic));
  ASSERT_EQ(sim.state().mode.assembly, 1);
  const auto path = AcrossParallelSingularity(sim.state().p_WE);
  double min_index_a = 1;
  Drag(sim, path, 3.0,
       [&](const StepInput&, const StepOutput& out) { min_index_a = std::min(min_index_a, out.index_a); });
  EXPECT_EQ(sim.state().mode.assembly, -1);
  EXPECT_EQ(sim.state().mode.working, (mechanisms::WorkingMode{1, 1}));
  EXPECT_LT((sim.state().p_WE - path(3.0)).norm(), 2e-3);
  EXPECT_LT(min_index_a, 0.05);
  EXPECT_EQ(internal::GetMultibodyModel(sim)->SolverFallbacks(), 0);  // the exact solver held throughout
  // The tracked mode is the simulated state's own.
  const mechanisms::FiveBarConfig c{sim.state().q[0], sim.state().q[1], sim.state().theta3, sim.state().theta4};
  EXPECT_EQ(mechanisms::AssemblyMode(c), -1);
}

TEST(SimulationTest, KinematicFiveBarRefusesToCrossAParallelSingularity) {
  Simulation sim(Params(MechanismKind::kFiveBar, Behaviour::kKinematic));
  const auto path = AcrossParallelSingularity(sim.state().p_WE);
  Drag(sim, path, 3.0, [&](const StepInput&, const StepOutput& out) {
    ASSERT_EQ(out.mode.assembly, 1);
    const mechanisms::FiveBarConfig c{out.q[0], out.q[1], out.theta3, out.theta4};
    ASSERT_EQ(mechanisms::AssemblyMode(c), 1);
    ASSERT_GT(std::sin(out.theta4 - out.theta3), 0.0);
  });
  EXPECT_TRUE(sim.state().clamped);
  // E waits at the singularity; the proxy went on, the spring pulls it back.
  EXPECT_GT((sim.state().p_WE - path(3.0)).norm(), 0.02);
  EXPECT_LT(sim.state().index_a, 1e-2);
  EXPECT_GT(sim.state().f_coupler_W.norm(), 10.0);
}

TEST(SimulationTest, KinematicSerialArmKeepsItsPostureThroughTheStretchedArm) {
  Simulation sim(Params(MechanismKind::kSerial, Behaviour::kKinematic));
  const double reach = std::get<kinhaptics::mechanisms::SerialArm>(sim.params().linkage).l1 +
                       std::get<kinhaptics::mechanisms::SerialArm>(sim.params().linkage).l2;
  ASSERT_TRUE(sim.Reset(Eigen::Vector2d(0.0, 0.8 * reach), Mode{}));
  // Out beyond the reach, round, and back in: the stretched arm is the boundary, not a way through.
  const auto path = [&](double t) {
    const double r = reach * (0.8 + 0.4 * std::sin(M_PI * t / 2.0));
    return Eigen::Vector2d(r * Eigen::Vector2d(-std::sin(0.3 * t), std::cos(0.3 * t)));
  };
  bool clamped = false;
  Drag(sim, path, 2.0, [&](const StepInput&, const StepOutput& out) {
    ASSERT_EQ(out.mode.posture, 1);
    ASSERT_GE(std::sin(out.q[1]), 0.0);
    ASSERT_LE(out.p_WE.norm(), reach * (1 + 1e-12));
    clamped = clamped || out.clamped;
  });
  EXPECT_TRUE(clamped);
  Drag(
      sim, [&](double t) { return path(2.0 + t); }, 2.0,
      [&](const StepInput&, const StepOutput& out) {
        ASSERT_EQ(out.mode.posture, 1);
        ASSERT_GE(std::sin(out.q[1]), 0.0);
      });
  EXPECT_GT(std::sin(sim.state().q[1]), 0.5);  // folded back in, in the same posture
}

TEST(SimulationTest, TwoRunsOfTheSameInputsAreBitIdentical) {
  for (auto kind : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    for (auto behaviour : {Behaviour::kKinematic, Behaviour::kDynamic}) {
      SimulationParams p = Params(kind, behaviour);
      p.physics.joint_friction = 0.002;
      p.friction.f1 = 0.9;  // friction over much of the path
      if (auto* fb = mechanisms::AsFiveBar(p.linkage)) fb->limits[0] = {true, -0.5, 2.0};
      if (auto* arm = mechanisms::AsSerial(p.linkage)) arm->limits[1] = {true, 0.3, 2.0};
      std::vector<StepOutput> runs[2];
      for (auto& run : runs) {
        Simulation sim(p);
        const Eigen::Vector2d c = sim.state().p_WE;
        run.reserve(3000);
        Drag(
            sim,
            [&](double t) {
              return Eigen::Vector2d(c + Eigen::Vector2d(0.06 * std::sin(2 * t), 0.05 * std::sin(3 * t)));
            },
            3.0, [&](const StepInput&, const StepOutput& out) { run.push_back(out); });
      }
      ASSERT_EQ(runs[0].size(), runs[1].size());
      for (std::size_t i = 0; i < runs[0].size(); ++i) {
        const StepOutput &a = runs[0][i], &b = runs[1][i];
        ASSERT_EQ(std::memcmp(a.q.data(), b.q.data(), sizeof(double) * 2), 0) << i;
        ASSERT_EQ(std::memcmp(a.p_WE.data(), b.p_WE.data(), sizeof(double) * 2), 0) << i;
        ASSERT_EQ(std::memcmp(a.v_WE.data(), b.v_WE.data(), sizeof(double) * 2), 0) << i;
        ASSERT_EQ(std::memcmp(a.f_coupler_W.data(), b.f_coupler_W.data(), sizeof(double) * 2), 0) << i;
        ASSERT_EQ(std::memcmp(a.f_friction_W.data(), b.f_friction_W.data(), sizeof(double) * 2), 0) << i;
        ASSERT_EQ(std::memcmp(a.joint_torque.data(), b.joint_torque.data(), sizeof(double) * 2), 0) << i;
        ASSERT_EQ(std::memcmp(&a.loop_gap, &b.loop_gap, sizeof(double)), 0) << i;
      }
    }
  }
}

TEST(SimulationTest, SetParamsKeepsTheModeAndTheNearestConfiguration) {
  for (auto behaviour : {Behaviour::kKinematic, Behaviour::kDynamic}) {
    SimulationParams p = Params(MechanismKind::kFiveBar, behaviour);
    Mode m{1, {1, -1}, 1};
    Simulation sim(p, m);
    const StepOutput before = sim.state();
    ASSERT_EQ(before.mode.working, m.working);
    std::get<kinhaptics::mechanisms::FiveBar>(p.linkage).l3 = 0.17;
    p.physics.mass[2] = 0.08;
    ASSERT_FALSE(sim.SetParams(p).has_value());
    const StepOutput& after = sim.state();
    EXPECT_EQ(after.mode, before.mode);
    // A 1 cm longer distal link moves the nearest pose by a few degrees, no more.
    EXPECT_LT((after.q - before.q).norm(), 0.15);
    EXPECT_EQ(std::get<kinhaptics::mechanisms::FiveBar>(sim.params().linkage).l3, 0.17);
    // A stop that excludes the current theta1 puts it on the stop.
    std::get<kinhaptics::mechanisms::FiveBar>(p.linkage).limits[0] = {true, before.q[0] + 0.1, before.q[0] + 1.0};
    ASSERT_FALSE(sim.SetParams(p).has_value());
    EXPECT_EQ(sim.state().mode.working, m.working);
    EXPECT_GE(sim.state().q[0], before.q[0] + 0.1);
    EXPECT_LT(sim.state().q[0], before.q[0] + 0.2);
  }
}

TEST(SimulationTest, SetParamsRejectsInvalidParamsAndKeepsTheState) {
  SimulationParams p = Params(MechanismKind::kSerial, Behaviour::kDynamic);
  Simulation sim(p);
  const Eigen::Vector2d e = sim.state().p_WE;
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).l2 = -3;
  const auto err = sim.SetParams(p);
  ASSERT_TRUE(err.has_value());
  EXPECT_NE(err->find("link length 1 "), std::string::npos) << *err;
  EXPECT_EQ(sim.state().p_WE, e);
  EXPECT_EQ(std::get<kinhaptics::mechanisms::SerialArm>(sim.params().linkage).l2,
            std::get<kinhaptics::mechanisms::SerialArm>(SimulationParams{}.linkage).l2);
}

TEST(SimulationTest, SetParamsSwitchesTheMechanism) {
  SimulationParams p = Params(MechanismKind::kSerial, Behaviour::kDynamic);
  Simulation sim(p);
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(MechanismKind::kFiveBar);
  ASSERT_FALSE(sim.SetParams(p).has_value());
  EXPECT_EQ(kinhaptics::engine::Kind(sim.params()), MechanismKind::kFiveBar);
  EXPECT_EQ(sim.state().mode, Mode{});
  EXPECT_LT((sim.state().p_WE - Simulation(p).state().p_WE).norm(), 1e-15);
  const Eigen::Vector2d e = sim.state().p_WE;
  Drag(
      sim, [&](double t) { return Eigen::Vector2d(e + Eigen::Vector2d(0.01 * t, 0)); }, 0.5);
  EXPECT_LT((sim.state().p_WE - (e + Eigen::Vector2d(0.005, 0))).norm(), 1e-3);
}

TEST(SimulationTest, SetParamsSwitchesBehaviourAtTheSamePose) {
  SimulationParams p = Params(MechanismKind::kSerial, Behaviour::kKinematic);
  Simulation sim(p, Mode{-1, {1, 1}, 1});
  const StepOutput before = sim.state();
  p.behaviour = Behaviour::kDynamic;
  ASSERT_FALSE(sim.SetParams(p).has_value());
  EXPECT_LT((sim.state().q - before.q).norm(), 1e-12);
  EXPECT_EQ(sim.state().mode.posture, -1);
}

TEST(SimulationTest, ResetAndSetModeChangeTheBranchAtTheSamePoint) {
  Simulation sim(Params(MechanismKind::kSerial, Behaviour::kKinematic));
  const Eigen::Vector2d e(0.1, 0.2);
  ASSERT_TRUE(sim.Reset(e, Mode{1, {1, 1}, 1}));
  EXPECT_LT((sim.state().p_WE - e).norm(), 1e-12);
  ASSERT_TRUE(sim.SetMode(Mode{-1, {1, 1}, 1}));
  EXPECT_EQ(sim.state().mode.posture, -1);
  EXPECT_LT((sim.state().p_WE - e).norm(), 1e-12);
  EXPECT_LT(std::sin(sim.state().q[1]), 0.0);
  EXPECT_FALSE(sim.Reset(Eigen::Vector2d(1.0, 0.0), Mode{}));  // out of reach: state unchanged
  EXPECT_LT((sim.state().p_WE - e).norm(), 1e-12);

  Simulation fb(Params(MechanismKind::kFiveBar, Behaviour::kDynamic));
  const Eigen::Vector2d p = fb.state().p_WE;
  ASSERT_TRUE(fb.SetMode(Mode{1, {-1, 1}, 1}));
  EXPECT_EQ(fb.state().mode.working, (mechanisms::WorkingMode{-1, 1}));
  EXPECT_LT((fb.state().p_WE - p).norm(), 1e-12);
  ASSERT_TRUE(fb.ResetJoints({1.9, 1.2}, -1));
  EXPECT_EQ(fb.state().mode.assembly, -1);
}

TEST(SimulationTest, NonFiniteInputIsTreatedAsNotEngaged) {
  for (auto behaviour : {Behaviour::kKinematic, Behaviour::kDynamic}) {
    Simulation sim(Params(MechanismKind::kFiveBar, behaviour));
    const Eigen::Vector2d e = sim.state().p_WE;
    StepInput in;
    in.engaged = true;
    in.p_WProxy = Eigen::Vector2d(NAN, 0.1);
    const StepOutput& out = sim.Step(in);
    EXPECT_EQ(out.ForceOnProxy(), Eigen::Vector2d::Zero());
    EXPECT_TRUE(out.p_WE.allFinite());
    EXPECT_LT((out.p_WE - e).norm(), 1e-12);
  }
}

TEST(SimulationTest, FrictionOpposesMotionNearASingularity) {
  for (auto behaviour : {Behaviour::kKinematic, Behaviour::kDynamic}) {
    // Serial, inside rendering: near the stretched arm index_j is small and the friction is c.
    SimulationParams p = Params(MechanismKind::kSerial, behaviour);
    p.rendering = mechanisms::RenderingMode::kInside;
    Simulation sim(p);
    const double r = std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).l1 +
                     std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).l2 -
                     1e-4;  // almost stretched: theta2 ~ 0.05 rad
    ASSERT_TRUE(sim.Reset(Eigen::Vector2d(0, r), Mode{}));
    ASSERT_LT(sim.state().definer, p.friction.f2);
    Drag(
        sim, [&](double t) { return Eigen::Vector2d(r * std::sin(-0.2 * t), r * std::cos(0.2 * t)); }, 0.5);
    const StepOutput& out = sim.state();
    EXPECT_NEAR(out.friction_magnitude, p.friction.c, 1e-12) << ToString(behaviour);
    EXPECT_NEAR(out.f_friction_W.norm(), p.friction.c, 1e-9) << ToString(behaviour);
    EXPECT_LT(out.f_friction_W.dot(out.v_WE), 0.0) << ToString(behaviour);
    EXPECT_EQ(out.ForceOnProxy(), out.f_coupler_W + out.f_friction_W);
  }
}

TEST(SimulationTest, StepNeverAllocatesOnceWarm) {
  for (auto kind : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    for (auto behaviour : {Behaviour::kKinematic, Behaviour::kDynamic}) {
      SimulationParams p = Params(kind, behaviour);
      p.physics.joint_friction = 0.001;
      if (auto* arm = mechanisms::AsSerial(p.linkage)) arm->limits[0] = {true, 0.0, 2.5};
      if (auto* fb = mechanisms::AsFiveBar(p.linkage)) fb->limits[1] = {true, -1.0, 0.6};
      Simulation sim(p);
      const Eigen::Vector2d c = sim.state().p_WE;
      const std::function<Eigen::Vector2d(double)> path = [&](double t) {
        return Eigen::Vector2d(c + Eigen::Vector2d(0.08 * std::sin(2 * t), 0.06 * std::sin(3 * t)));
      };
      const std::function<void(const StepInput&, const StepOutput&)> none;
      internal::BulletAllocationCount();
      Drag(sim, path, 0.2, none);
      const long news = testing::AllocationCount();
      const long bullet = internal::BulletAllocationCount();
      Drag(sim, path, 3.0, none);
      EXPECT_EQ(testing::AllocationCount(), news) << ToString(kind) << " " << ToString(behaviour);
      EXPECT_EQ(internal::BulletAllocationCount(), bullet) << ToString(kind) << " " << ToString(behaviour);
    }
  }
}

}  // namespace
}  // namespace kinhaptics::engine
