// Tests compare_ghost.cpp and its use by the servo loop: the ghost runs the other behaviour from the same
// proxy, the device feels only the main simulation, and the ghost follows resets and can be switched off.
#include "kinhaptics/haptics/compare_ghost.h"

#include <gtest/gtest.h>

#include <vector>

#include "kinhaptics/haptics/scripted_hand.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::haptics {
namespace {

struct DragRun {
  std::vector<Eigen::Vector3d> forces;  // sent to the device, per tick
  double main_lag_max = 0;              // |proxy - E| of the main (dynamic) simulation [m]
  double ghost_lag_max = 0;             // the same for the ghost [m]
  double distance_max = 0;              // |E_main - E_ghost| [m]
  bool ghost_ran = false;
  engine::Behaviour ghost_behaviour = engine::Behaviour::kDynamic;
};

// A dynamic serial arm with heavy links dragged fast along a straight line by the scripted hand.
DragRun DragFast(bool compare) {
  engine::SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(engine::MechanismKind::kSerial);
  p.behaviour = engine::Behaviour::kDynamic;
  p.physics.mass = {0.6, 0.45, 0.05, 0.05};
  ServoLoopConfig c;
  c.sim = p;
  c.start_device = DeviceKind::kScripted;
  c.scripted_mapping = WorkspaceMapping{};
  ScriptedHandParams hp;
  hp.speed = 0.5;
  hp.stiffness = 1000;
  hp.damping = 20;
  MouseDevice mouse;
  ScriptedHand hand(hp);
  ServoLoop loop(c, ServoDevices{&mouse, &hand, nullptr});
  loop.simulation().Reset({0.25, 0.0}, engine::Mode{});
  hand.SetPath({{0.25, 0.0, 0}, {0.25, 0.15, 0}, {0.05, 0.15, 0}});
  if (compare) loop.Send(Command::SetCompare(true));
  DragRun r;
  for (int i = 0; i < 1000; ++i) {
    loop.Tick();
    const Snapshot& s = loop.last();
    r.forces.push_back(s.f_D_sent);
    if (!s.engaged) continue;
    r.main_lag_max = std::max(r.main_lag_max, (s.p_WProxy - s.step.p_WE).norm());
    if (s.compare) {
      r.ghost_ran = true;
      r.ghost_behaviour = s.params.behaviour == engine::Behaviour::kDynamic ? engine::Behaviour::kKinematic
                                                                            : engine::Behaviour::kDynamic;
      r.ghost_lag_max = std::max(r.ghost_lag_max, (s.p_WProxy - s.ghost.p_WE).norm());
      r.distance_max = std::max(r.distance_max, (s.step.p_WE - s.ghost.p_WE).norm());
    }
  }
  return r;
}

TEST(CompareGhostTest, GhostRunsTheOtherBehaviourFromTheSameProxy) {
  const DragRun r = DragFast(true);
  ASSERT_TRUE(r.ghost_ran);
  EXPECT_EQ(r.ghost_behaviour, engine::Behaviour::kKinematic);
  EXPECT_LE(r.ghost_lag_max, 1e-9);  // the kinematic ghost sits on the proxy
  EXPECT_GE(r.main_lag_max, 3e-3);   // the heavy dynamic arm lags it
  EXPECT_GE(r.distance_max, 3e-3);   // so the two end-effectors part
}

TEST(CompareGhostTest, TheDeviceFeelsOnlyTheMainSimulation) {
  const DragRun with = DragFast(true);
  const DragRun without = DragFast(false);
  ASSERT_EQ(with.forces.size(), without.forces.size());
  for (std::size_t i = 0; i < with.forces.size(); ++i) ASSERT_EQ(with.forces[i], without.forces[i]) << "tick " << i;
}

TEST(CompareGhostTest, FollowsAResetAndSwitchesOff) {
  engine::SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(engine::MechanismKind::kFiveBar);
  MouseDevice mouse;
  ServoLoopConfig c;
  c.sim = p;
  ServoLoop loop(c, ServoDevices{&mouse, nullptr, nullptr});
  loop.Send(Command::SetCompare(true));
  loop.Tick();
  ASSERT_TRUE(loop.last().compare);
  const Eigen::Vector2d target = loop.last().step.p_WE + Eigen::Vector2d(0.01, 0.01);
  loop.Send(Command::Reset(target, loop.last().step.mode));
  loop.Tick();
  EXPECT_LT((loop.last().ghost.p_WE - loop.last().step.p_WE).norm(), 1e-9);
  loop.Send(Command::SetCompare(false));
  loop.Tick();
  EXPECT_FALSE(loop.last().compare);
}

TEST(CompareGhostTest, ParamsTheOtherBehaviourRefusesSwitchItOffWithANotice) {
  // A kinematic five-bar with links so light that the explicit coupler would be unstable on them
  // (Validate's dynamic bound): fine kinematic, refused as the dynamic ghost.
  engine::SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(engine::MechanismKind::kFiveBar);
  MouseDevice mouse;
  ServoLoopConfig c;
  c.sim = p;
  ServoLoop loop(c, ServoDevices{&mouse, nullptr, nullptr});
  loop.Send(Command::SetCompare(true));
  loop.Tick();
  ASSERT_TRUE(loop.last().compare);
  engine::SimulationParams light = p;
  light.physics.mass = {1e-4, 1e-4, 1e-4, 1e-4};
  light.behaviour = engine::Behaviour::kDynamic;
  ASSERT_TRUE(engine::Validate(light).has_value()) << "the test needs params the dynamic behaviour refuses";
  light.behaviour = engine::Behaviour::kKinematic;
  ASSERT_FALSE(engine::Validate(light).has_value());
  const std::uint32_t notices = loop.last().notice_count;
  loop.Send(Command::SetParams(light));
  loop.Tick();
  EXPECT_FALSE(loop.last().compare);
  EXPECT_EQ(loop.last().notice, Notice::kParamsRejected);
  EXPECT_GT(loop.last().notice_count, notices);
  EXPECT_EQ(loop.last().params.physics.mass[0], 1e-4);  // the main simulation took them
}

TEST(CompareGhostTest, OtherSwapsTheBehaviours) {
  EXPECT_EQ(Other(engine::Behaviour::kKinematic), engine::Behaviour::kDynamic);
  EXPECT_EQ(Other(engine::Behaviour::kDynamic), engine::Behaviour::kKinematic);
}

}  // namespace
}  // namespace kinhaptics::haptics
