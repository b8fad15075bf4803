// Tests servo_loop.cpp through whole ticks: friction felt at the device (opposes velocity, equals F(d)
// while sliding, holds a hand pushing below F(d), no sign flips at rest, only dissipates over a closed
// loop), the scripted hand slowed by friction and blocked by a joint-limit stop, bounded engage ramps,
// the pseudo-haptic mouse, the tick trace, commands and refusals. The stylus: servo_loop_stylus_test.cpp;
// the loop's own thread and real time: servo_loop_thread_test.cpp.
#include "servo_loop_test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace kinhaptics::haptics {
namespace {

using namespace servo_test;  // the helpers these tests share (servo_loop_test_util.h)
using engine::SimulationParams;
using mechanisms::RenderingMode;

TEST(ServoLoopTest, EndEffectorFollowsTheScriptedHandWithoutFriction) {
  Rig rig(UniformFriction(0.0), StrongHand(), {{0.30, 0.0, 0}, {0.30, 0.05, 0}});
  for (int i = 0; i < 3000 && !rig.hand.done(); ++i) {
    rig.loop->Tick();
    const Snapshot& s = rig.loop->last();
    ASSERT_EQ(s.device, DeviceKind::kScripted);
    EXPECT_LT((s.step.p_WE - s.p_WProxy).norm(), 1e-3);  // kinematic: E on the proxy
  }
  EXPECT_TRUE(rig.hand.done());
}

TEST(ServoLoopTest, FrictionOpposesVelocityAndEqualsFdWhileSliding) {
  constexpr double kC = 1.5;
  Rig rig(UniformFriction(kC), StrongHand(), {{0.30, 0.0, 0}, {0.30, 0.08, 0}});
  int sliding_ticks = 0;
  for (int i = 0; i < 2000; ++i) {
    rig.loop->Tick();
    const Snapshot& s = rig.loop->last();
    ASSERT_TRUE(s.engaged);
    // The device gets the engine's rendering: coupler + friction, in newtons, axes unchanged.
    if (s.engage == EngageState::kEngaged) {
      EXPECT_NEAR(s.f_D_sent.x(), s.step.ForceOnProxy().x(), kForceTol);
      EXPECT_NEAR(s.f_D_sent.y(), s.step.ForceOnProxy().y(), kForceTol);
    }
    if (i < 300 || s.step.v_WE.norm() < 0.02) continue;  // past the breakaway, steadily sliding
    ++sliding_ticks;
    EXPECT_NEAR(s.step.friction_magnitude, kC, kForceTol);
    EXPECT_NEAR(s.step.f_friction_W.norm(), kC, kForceTol);
    const double cosine = s.step.f_friction_W.dot(s.step.v_WE) / (kC * s.step.v_WE.norm());
    EXPECT_LT(cosine, -0.99) << i;
  }
  EXPECT_GT(sliding_ticks, 500);
}

TEST(ServoLoopTest, FrictionHoldsAHandPushingBelowFdWithoutSignFlips) {
  constexpr double kC = 1.5;
  ScriptedHandParams hp = StrongHand();
  hp.max_lead = 0.004;  // the hand pushes with at most 200 N/m * 4 mm = 0.8 N < F(d) = 1.5 N
  Rig rig(UniformFriction(kC), hp, {{0.30, 0.0, 0}, {0.30, 0.08, 0}});
  int flips = 0;
  double prev_fy = 0;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  for (int i = 0; i < 2000; ++i) {
    rig.loop->Tick();
    const Snapshot& s = rig.loop->last();
    if (i == 0) start = s.step.p_WE;
    const double fy = s.step.f_friction_W.y();
    if (i > 50 && fy * prev_fy < 0) ++flips;
    if (i > 50) {
      EXPECT_LT(fy, 0.0) << i;  // holding against the +y push
    }
    prev_fy = fy;
  }
  const Snapshot& s = rig.loop->last();
  EXPECT_EQ(flips, 0);
  // Held: only the friction spring's stretch (F/k = 0.5 mm at most) separates E from where it was caught.
  EXPECT_LT((s.step.p_WE - start).norm(), 1e-3);
  EXPECT_LT(rig.hand.progress(), 0.01);
}

TEST(ServoLoopTest, FrictionOnlyDissipatesOverAClosedLoop) {
  // A closed path from d = 1 (no friction) out to d ~ 0.3 (F ~ 0.7 N) and back, with the paper's law.
  constexpr double kC = 1.5;
  const SimulationParams p = SerialParams(kC, 0.5, 0.1);
  const std::vector<Eigen::Vector3d> path = {
      {0.25, 0.0, 0}, {0.345, 0.0, 0}, {0.335, 0.06, 0}, {0.24, 0.06, 0}, {0.25, 0.0, 0}};
  Rig rig(p, StrongHand(), path);
  double work = 0;  // work of the friction on the proxy [J]
  Eigen::Vector2d prev = Eigen::Vector2d::Zero();
  double max_prefix = -1;
  const double stored_max = kC * kC / (2.0 * p.friction_stiffness);  // energy the friction spring holds
  int ticks = 0;
  for (; ticks < 20000 && !rig.hand.done(); ++ticks) {
    rig.loop->Tick();
    const Snapshot& s = rig.loop->last();
    if (ticks > 0) work += s.step.f_friction_W.dot(s.p_WProxy - prev);
    prev = s.p_WProxy;
    max_prefix = std::max(max_prefix, work);
  }
  EXPECT_TRUE(rig.hand.done());
  EXPECT_LT(work, -1e-3);                    // it took energy out
  EXPECT_LE(max_prefix, stored_max + 1e-9);  // and never gave back more than its spring stored
}

TEST(ServoLoopTest, ScriptedHandIsSlowedByFriction) {
  auto time_to_arrive = [](double c) {
    Rig rig(UniformFriction(c), StrongHand(), {{0.30, 0.0, 0}, {0.30, 0.06, 0}});
    int ticks = 0;
    while (!rig.hand.done() && ticks < 20000) {
      rig.loop->Tick();
      ++ticks;
    }
    return ticks;
  };
  const int free = time_to_arrive(0.0);
  const int with_friction = time_to_arrive(1.5);
  EXPECT_LT(free, 20000);
  EXPECT_GT(with_friction, 1.25 * free);
}

TEST(ServoLoopTest, ScriptedHandIsBlockedByAJointLimitStop) {
  SimulationParams p = UniformFriction(0.0);
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, -1.0, 0.8};
  const double half_pi = 0.5 * mechanisms::kPi;
  std::vector<Eigen::Vector3d> arc;
  for (double t1 = 0.2; t1 <= 1.4 + 1e-9; t1 += 0.1)
    arc.push_back(ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), t1, half_pi));
  Rig rig(p, StrongHand(), arc);
  double max_t1 = -10;
  for (int i = 0; i < 15000; ++i) {
    rig.loop->Tick();
    max_t1 = std::max(max_t1, rig.loop->last().step.q.x());
  }
  const Snapshot& s = rig.loop->last();
  EXPECT_LE(max_t1, 0.8 + 1e-6);
  EXPECT_TRUE(s.step.at_limit);
  EXPECT_FALSE(rig.hand.done());
  // The stylus is held at the stop: at most the hand's push over the coupler stiffness, 4 N / 2000 N/m.
  EXPECT_LT((s.p_WProxy - s.step.p_WE).norm(), 2.5e-3);
}

TEST(ServoLoopTest, EngageRampIsBoundedPerMillisecond) {
  SimulationParams p = UniformFriction(0.0);
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(engine::MechanismKind::kSerial);
  p.behaviour = engine::Behaviour::kDynamic;
  ScriptedHandParams hp = StrongHand();
  hp.speed = 0.5;
  MouseDevice mouse;
  ScriptedHand hand(hp);
  ServoLoopConfig config = ConfigFor(p, DeviceKind::kScripted);
  config.safety.ramp_rate = 200.0;  // 0.2 N per ms: slower than the coupler builds up
  ServoLoop loop(config, ServoDevices{&mouse, &hand, nullptr});
  const Eigen::Vector2d e0 = loop.last().step.p_WE;
  const double max_step = config.safety.ramp_rate * kDt + 1e-12;
  int ramp_ticks = 0;
  for (int round = 0; round < 3; ++round) {
    hand.SetPath({{e0.x(), e0.y(), 0}, {e0.x() + 0.04, e0.y(), 0}, {e0.x(), e0.y(), 0}});
    Eigen::Vector3d prev = Eigen::Vector3d::Zero();
    EngageState prev_state = EngageState::kReleased;
    for (int i = 0; i < 400; ++i) {
      loop.Tick();
      const Snapshot& s = loop.last();
      const bool ramping =
          s.engage == EngageState::kWaiting || s.engage == EngageState::kRamping || prev_state != EngageState::kEngaged;
      if (ramping) {
        EXPECT_LE((s.f_D_sent - prev).norm(), max_step) << round << " " << i;
      }
      if (s.engage == EngageState::kRamping) ++ramp_ticks;
      prev = s.f_D_sent;
      prev_state = s.engage;
    }
    hand.SetGrip(false);
    loop.Tick();
    EXPECT_EQ(loop.last().f_D_sent.norm(), 0.0);  // nothing held: no force
  }
  EXPECT_GE(ramp_ticks, 3);
}

TEST(ServoLoopTest, ForceFeedbackOffKeepsTheCuesAndSendsZero) {
  Rig rig(UniformFriction(1.5), StrongHand(), {{0.30, 0.0, 0}, {0.30, 0.08, 0}});
  rig.loop->Send(Command::SetForceFeedback(false));
  for (int i = 0; i < 500; ++i) {
    rig.loop->Tick();
    const Snapshot& s = rig.loop->last();
    EXPECT_FALSE(s.force_feedback);
    EXPECT_EQ(s.f_D_sent.norm(), 0.0);
  }
  const Snapshot& s = rig.loop->last();
  EXPECT_NEAR(s.step.friction_magnitude, 1.5, kForceTol);  // the cue (and the friction) still computed
  EXPECT_GT(s.f_D_command.norm(), 0.5);
  // Without the force the hand is not held back: it moves freely.
  EXPECT_GT(rig.hand.progress(), 0.03);
}

// The displayed proxy of the mouse lags a moving cursor by `lag` [m] after `ms` ticks.
double MouseLag(const SimulationParams& p, const Eigen::Vector2d& from, const Eigen::Vector2d& to, int ms) {
  MouseDevice mouse;
  ServoLoop loop(ConfigFor(p, DeviceKind::kMouse), ServoDevices{&mouse, nullptr, nullptr});
  EXPECT_TRUE(loop.simulation().Reset(from, engine::Mode{}));
  mouse.SetCursor(from, true);
  loop.Tick();
  for (int i = 1; i <= ms; ++i) {
    mouse.SetCursor(from + (to - from) * (static_cast<double>(i) / ms), true);
    loop.Tick();
  }
  return (loop.last().p_WProxy - to).norm();
}

TEST(ServoLoopTest, PseudoHapticMouseLagsWhereFrictionIsHighAndNotWhereDIsOne) {
  // d = |sin theta2| ~ 1 along |p| = 0.25 (F = 0 with f1 = 0.5); uniform F = c along |p| ~ 0.30.
  const double lag_free = MouseLag(SerialParams(1.5, 0.5, 0.1), {0.25, 0.0}, {0.25, 0.03}, 300);
  const double lag_high = MouseLag(UniformFriction(1.5), {0.30, 0.0}, {0.30, 0.03}, 300);
  EXPECT_LT(lag_free, 1e-12);
  EXPECT_GT(lag_high, 0.005);
}

// The tick trace: one sample per tick, in order, with what the snapshot of that tick said (the GUI's
// evaluation times trials from these, not from its frames).
TEST(ServoLoopTest, TickTraceHoldsEveryTickInOrder) {
  MouseDevice mouse;
  ServoLoopConfig cfg = ConfigFor(UniformFriction(1.5), DeviceKind::kMouse);
  cfg.tick_trace = true;
  ServoLoop loop(cfg, ServoDevices{&mouse, nullptr, nullptr});
  const Eigen::Vector2d e0 = loop.last().step.p_WE;
  mouse.PushKnot({0.0, e0, true, false});
  mouse.PushKnot({0.2, e0 + Eigen::Vector2d(0.0, 0.02), true, true});
  std::vector<TickSample> samples;
  for (int i = 0; i < 300; ++i) {
    loop.Tick();
    TickSample t;
    ASSERT_TRUE(loop.ReadTickSample(&t));
    EXPECT_EQ(t.tick, loop.last().tick);
    EXPECT_EQ(t.time, loop.last().step.time);
    EXPECT_EQ(t.p_WE, loop.last().step.p_WE);
    EXPECT_EQ(t.engaged, loop.last().engaged);
    samples.push_back(t);
  }
  TickSample none;
  EXPECT_FALSE(loop.ReadTickSample(&none));
  for (std::size_t i = 1; i < samples.size(); ++i) EXPECT_EQ(samples[i].tick, samples[i - 1].tick + 1);
  EXPECT_TRUE(samples.back().engaged);
  EXPECT_GT((samples.back().p_WE - e0).norm(), 0.005);  // E followed the path
  // Without a reader past the queue's size, the newest are dropped and counted.
  loop.RunTicks(5000);
  EXPECT_GT(loop.last().stats.trace_dropped, 0u);
}

// Without tick_trace the loop queues nothing.
TEST(ServoLoopTest, NoTickTraceByDefault) {
  MouseDevice mouse;
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kMouse), ServoDevices{&mouse, nullptr, nullptr});
  loop.RunTicks(10);
  TickSample t;
  EXPECT_FALSE(loop.ReadTickSample(&t));
  EXPECT_EQ(loop.last().stats.trace_dropped, 0u);
}

TEST(ServoLoopTest, ReleasedMouseSendsNoForceAndDoesNotMoveE) {
  MouseDevice mouse;
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kMouse), ServoDevices{&mouse, nullptr, nullptr});
  const Eigen::Vector2d e0 = loop.last().step.p_WE;
  mouse.SetCursor(e0 + Eigen::Vector2d(0.02, 0.0), false);
  loop.RunTicks(100);
  EXPECT_FALSE(loop.last().engaged);
  EXPECT_NEAR((loop.last().step.p_WE - e0).norm(), 0.0, 1e-12);
  EXPECT_EQ(loop.last().f_D_sent.norm(), 0.0);
}

TEST(ServoLoopTest, HeadlessRunsAreDeterministic) {
  SimulationParams p = SerialParams(1.5, 0.5, 0.1);
  p.behaviour = engine::Behaviour::kDynamic;
  auto run = [&] {
    Rig rig(p, StrongHand(), {{0.25, 0.0, 0}, {0.33, 0.05, 0}});
    rig.loop->RunTicks(1500);
    return rig.loop->last();
  };
  const Snapshot a = run();
  const Snapshot b = run();
  EXPECT_EQ(a.tick, 1500u);
  EXPECT_EQ(a.step.p_WE, b.step.p_WE);
  EXPECT_EQ(a.f_D_sent, b.f_D_sent);
}

TEST(ServoLoopTest, ParamsCommandRebuildsOrIsRejectedWithANotice) {
  MouseDevice mouse;
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kMouse), ServoDevices{&mouse, nullptr, nullptr});
  SimulationParams next = UniformFriction(0.7);
  loop.Send(Command::SetParams(next));
  loop.Tick();
  EXPECT_NEAR(loop.last().params.friction.c, 0.7, 0.0);
  EXPECT_EQ(loop.last().stats.rebuild_ticks, 1u);
  SimulationParams bad = next;
  bad.friction.c = -1.0;
  loop.Send(Command::SetParams(bad));
  loop.Tick();
  EXPECT_EQ(loop.last().notice, Notice::kParamsRejected);
  EXPECT_NE(std::strstr(loop.last().message, "friction c "), nullptr) << loop.last().message;
  EXPECT_NEAR(loop.last().params.friction.c, 0.7, 0.0);
}

// The friction law is fitted into the active device's envelope and the snapshot says so; a new c or a
// new device is fitted again; the pseudo-haptic ratio is F(d) over the c rendered.
TEST(ServoLoopTest, FrictionIsFittedIntoTheDevicesEnvelope) {
  const std::vector<Eigen::Vector3d> path{{0.25, 0.10, 0}, {0.25, 0.10, 0}};
  Rig rig(UniformFriction(1.5), ScriptedHandParams{}, path);  // Touch-like: 0.88 N continuous
  rig.loop->RunTicks(5);
  const Snapshot& s = rig.loop->last();
  EXPECT_TRUE(s.friction_fit.fitted);
  EXPECT_EQ(s.friction_fit.c_scene, 1.5);
  EXPECT_NEAR(s.friction_fit.c_rendered, FitFrictionLaw(1.5, TouchEnvelope()).c_rendered, 1e-12);
  EXPECT_NEAR(s.step.friction_magnitude, s.friction_fit.c_rendered, 1e-12);  // F(d) = c here, fitted
  SimulationParams low = UniformFriction(0.5);
  rig.loop->Send(Command::SetParams(low));
  rig.loop->RunTicks(5);
  EXPECT_FALSE(rig.loop->last().friction_fit.fitted);
  EXPECT_EQ(rig.loop->last().friction_fit.c_rendered, 0.5);
  // A device with room for the scene's c: nothing fitted.
  Rig strong(UniformFriction(1.5), StrongHand(), path);
  strong.loop->RunTicks(5);
  EXPECT_FALSE(strong.loop->last().friction_fit.fitted);
  EXPECT_EQ(strong.loop->last().friction_fit.c_rendered, 1.5);
}

TEST(ServoLoopTest, SelectingAnAbsentDeviceKeepsTheMouseWithANotice) {
  MouseDevice mouse;
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kMouse), ServoDevices{&mouse, nullptr, nullptr});
  loop.Send(Command::SelectDevice(DeviceKind::kStylus));
  loop.Tick();
  EXPECT_EQ(loop.last().device, DeviceKind::kMouse);
  EXPECT_EQ(loop.last().notice, Notice::kDeviceNotReady);
}

TEST(ServoLoopTest, RefusesAMissingMouseAndAMismatchedPeriod) {
  ServoLoopConfig c = ConfigFor(UniformFriction(1.5), DeviceKind::kMouse);
  EXPECT_THROW(ServoLoop(c, ServoDevices{}), std::invalid_argument);
  MouseDevice mouse;
  c.period = 2e-3;
  EXPECT_THROW(ServoLoop(c, ServoDevices{&mouse, nullptr, nullptr}), std::invalid_argument);
}

// A device whose readings are not finite (a broken driver).
class NanDevice final : public TestForceDevice {
 public:
  bool Read(DeviceState* s) override {
    s->p_D = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    s->buttons = 1;
    return true;
  }
  bool WriteForce(const Eigen::Vector3d& f) override {
    max_sent = std::max(max_sent, f.norm());
    finite = finite && f.allFinite();
    return true;
  }
  double max_sent = 0;
  bool finite = true;
};

TEST(ServoLoopTest, NonFiniteReadingsGiveZeroForceAndAreCounted) {
  MouseDevice mouse;
  NanDevice nan_device;
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kScripted), ServoDevices{&mouse, &nan_device, nullptr});
  loop.RunTicks(50);
  EXPECT_EQ(loop.last().stats.nonfinite, 50u);
  EXPECT_FALSE(loop.last().engaged);
  EXPECT_TRUE(nan_device.finite);
  EXPECT_EQ(nan_device.max_sent, 0.0);
}

}  // namespace
}  // namespace kinhaptics::haptics
