// Tests servo_loop.cpp through whole ticks: friction felt at the device (opposes velocity, equals F(d)
// while sliding, holds a hand pushing below F(d), no sign flips at rest, only dissipates over a closed
// loop), the scripted hand slowed by friction and blocked by a joint-limit stop, bounded engage ramps,
// the pseudo-haptic mouse, the OpenHaptics stylus through the stand-in HD library (axes, units, limits,
// faults and fallback), commands and snapshots across threads, and the deadline-miss fallback.
#include "kinhaptics/haptics/servo_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <thread>
#include <vector>

#include "fake_hd_client.h"
#include "kinhaptics/haptics/openhaptics_device.h"
#include "kinhaptics/haptics/scripted_hand.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::haptics {
namespace {

using engine::SimulationParams;
using mechanisms::RenderingMode;

constexpr double kDt = 1e-3;
constexpr double kForceTol = 1e-9;  // forces are copied, not recomputed: only rounding

// Serial arm (l1 0.2, l2 0.15), kinematic, friction on the inside definer |sin theta2|.
SimulationParams SerialParams(double c, double f1, double f2) {
  SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(engine::MechanismKind::kSerial);
  p.behaviour = engine::Behaviour::kKinematic;
  p.rendering = RenderingMode::kInside;
  p.friction.c = c;
  p.friction.f1 = f1;
  p.friction.f2 = f2;
  return p;
}
// F(d) = c wherever |sin theta2| <= 0.99: a uniform friction over the region the tests use.
SimulationParams UniformFriction(double c) { return SerialParams(c, 1.0, 0.99); }

ScriptedHandParams StrongHand() {
  ScriptedHandParams h;
  h.max_peak_force = 10.0;  // no saturation in the friction tests: the device sees the raw rendering
  h.max_continuous_force = 8.0;
  return h;
}

ServoLoopConfig ConfigFor(const SimulationParams& p, DeviceKind start) {
  ServoLoopConfig c;
  c.sim = p;
  c.start_device = start;
  return c;
}

// A point of the serial arm at theta1 = t1, theta2 = t2, in W [m].
Eigen::Vector3d ArmPoint(const mechanisms::SerialArm& arm, double t1, double t2) {
  const Eigen::Vector2d p = mechanisms::EndEffectorPosition(arm, {t1, t2});
  return {p.x(), p.y(), 0.0};
}

struct Rig {
  MouseDevice mouse;
  ScriptedHand hand;
  std::unique_ptr<ServoLoop> loop;
  Rig(const SimulationParams& p, const ScriptedHandParams& hp, const std::vector<Eigen::Vector3d>& path)
      : hand(hp) {
    hand.SetPath(path);
    loop = std::make_unique<ServoLoop>(ConfigFor(p, DeviceKind::kScripted), ServoDevices{&mouse, &hand, nullptr});
    engine::Mode mode;
    EXPECT_TRUE(loop->simulation().Reset(path.front().head<2>(), mode));
  }
};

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
  const std::vector<Eigen::Vector3d> path = {{0.25, 0.0, 0}, {0.345, 0.0, 0}, {0.335, 0.06, 0},
                                             {0.24, 0.06, 0}, {0.25, 0.0, 0}};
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
  EXPECT_LT(work, -1e-3);                        // it took energy out
  EXPECT_LE(max_prefix, stored_max + 1e-9);      // and never gave back more than its spring stored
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
  for (double t1 = 0.2; t1 <= 1.4 + 1e-9; t1 += 0.1) arc.push_back(ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), t1, half_pi));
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
      const bool ramping = s.engage == EngageState::kWaiting || s.engage == EngageState::kRamping ||
                           prev_state != EngageState::kEngaged;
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

// A force device of these tests (1 N, in the scripted slot) that opens and never fails; Read is a subclass's.
class TestForceDevice : public Device {
 public:
  TestForceDevice() { info_.max_peak_force = info_.max_continuous_force = 1.0; info_.renders_force = true; }
  bool Open() override { return true; }
  void Close() override {}
  DeviceKind kind() const override { return DeviceKind::kScripted; }
  const DeviceInfo& info() const override { return info_; }
  bool WriteForce(const Eigen::Vector3d&) override { return true; }
  DeviceError error() const override { return DeviceError::kNone; }

 private:
  DeviceInfo info_;
};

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

// --- The OpenHaptics stylus through the stand-in HD library, stepped by hand (manual fake scheduler). ---

struct StylusRig {
  FakeHdClient fake;
  MouseDevice mouse;
  OpenHapticsDevice stylus;
  std::unique_ptr<ServoLoop> loop;
  SimulationParams params;
  explicit StylusRig(const SimulationParams& p, bool open = true) : stylus(Params()), params(p) {
    fake.set_manual(1);
    if (open) {
      EXPECT_TRUE(stylus.Open());
    }
    ServoLoopConfig c = ConfigFor(p, DeviceKind::kStylus);
    c.stylus_mapping.offset_W = {0.0, 0.0};  // device origin at the scene origin, metres for metres
    loop = std::make_unique<ServoLoop>(c, ServoDevices{&mouse, nullptr, &stylus});
  }
  static OpenHapticsParams Params() {
    OpenHapticsParams p;
    p.library = FakeHdClient::Path();
    return p;
  }
  // One HD frame then one servo tick; the frame sends the force of the previous tick.
  void Step() {
    fake.run_frames(1);
    loop->Tick();
  }
  void PlaceStylus(const Eigen::Vector3d& p_m) { fake.set_hand(p_m.x() * 1e3, p_m.y() * 1e3, p_m.z() * 1e3, 0.0); }
};

TEST(ServoLoopStylusTest, ForcesReachTheDeviceInNewtonsWithAxesMapped) {
  SimulationParams p = UniformFriction(0.0);
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, -1.0, 0.8};
  StylusRig rig(p);
  const double half_pi = 0.5 * mechanisms::kPi;
  const Eigen::Vector3d stop = ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.8, half_pi);
  // Tangent of increasing theta1 at the stop: pushing along it pushes into the stop.
  const Eigen::Vector3d tangent = (ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.8 + 1e-6, half_pi) - stop).normalized();
  ASSERT_TRUE(rig.loop->simulation().Reset(stop.head<2>(), engine::Mode{}));
  rig.PlaceStylus(stop);
  rig.fake.set_buttons(1);
  for (int i = 0; i < 20; ++i) rig.Step();
  ASSERT_EQ(rig.loop->last().device, DeviceKind::kStylus);
  ASSERT_TRUE(rig.loop->last().engaged);
  // Push 0.2 mm into the stop and lift 0.5 mm toward the user, slowly.
  const Eigen::Vector3d target = stop + 0.2e-3 * tangent + Eigen::Vector3d(0, 0, 0.5e-3);
  for (int i = 1; i <= 100; ++i) {
    rig.PlaceStylus(stop + (target - stop) * (i / 100.0));
    rig.Step();
  }
  for (int i = 0; i < 200; ++i) rig.Step();
  const Snapshot s = rig.loop->last();
  rig.fake.run_frames(1);  // sends s.f_D_sent
  double f[3];
  rig.fake.force(rig.fake.force_count() - 1, f);
  const Eigen::Vector3d sent(f[0], f[1], f[2]);
  EXPECT_NEAR((sent - s.f_D_sent).norm(), 0.0, kForceTol);
  EXPECT_EQ(s.engage, EngageState::kEngaged);
  // In the plane: the engine's force on the proxy, pushing back out of the stop.
  EXPECT_NEAR(sent.x(), s.step.ForceOnProxy().x(), kForceTol);
  EXPECT_NEAR(sent.y(), s.step.ForceOnProxy().y(), kForceTol);
  EXPECT_LT(sent.dot(tangent), -0.2);  // about 2000 N/m * 0.2 mm = 0.4 N
  // Out of the plane: the virtual plane pulls the stylus back, -k z = -600 N/m * 0.5 mm.
  EXPECT_NEAR(sent.z(), -600.0 * 0.5e-3, 1e-6);
  EXPECT_EQ(rig.fake.protocol_errors(), 0);
}

TEST(ServoLoopStylusTest, NeverSendsMoreThanTheLimitOrANonFiniteForce) {
  SimulationParams p = UniformFriction(1.5);
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, -1.0, 0.8};
  StylusRig rig(p);
  const double half_pi = 0.5 * mechanisms::kPi;
  const Eigen::Vector3d stop = ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.8, half_pi);
  ASSERT_TRUE(rig.loop->simulation().Reset(ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.5, half_pi).head<2>(), engine::Mode{}));
  rig.PlaceStylus(ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.5, half_pi));
  rig.fake.set_buttons(1);
  for (int i = 0; i < 10; ++i) rig.Step();
  // A hand spring drives the fake stylus deep past the stop and out of the plane: the rendering asks for
  // far more than the device's 3.3 N peak, 0.88 N continuous.
  const Eigen::Vector3d beyond = ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 1.2, half_pi) + Eigen::Vector3d(0, 0, 0.03);
  rig.fake.set_hand(beyond.x() * 1e3, beyond.y() * 1e3, beyond.z() * 1e3, 400.0);
  double max_command = 0;
  for (int i = 0; i < 1500; ++i) {
    rig.Step();
    max_command = std::max(max_command, rig.loop->last().f_D_command.norm());
    EXPECT_LE(rig.loop->last().f_D_sent.norm(), 3.3 + 1e-12);
    if (i > 400) {
      EXPECT_LE(rig.loop->last().f_D_sent.norm(), 0.88 + 1e-12) << i;
    }
  }
  EXPECT_GT(max_command, 3.3);
  EXPECT_GT(rig.loop->last().stats.saturated, 0u);
  EXPECT_LE(rig.fake.max_force_norm(), 3.3);
  EXPECT_EQ(rig.fake.over_limit_forces(), 0);
  EXPECT_EQ(rig.fake.nonfinite_forces(), 0);
  EXPECT_EQ(rig.loop->last().device, DeviceKind::kStylus);
  (void)stop;
}

TEST(ServoLoopStylusTest, InitFailureFallsBackToTheMouseCleanly) {
  FakeHdClient pre;  // keep the library loaded with the failure armed
  pre.set_fail_init(1);
  StylusRig rig(UniformFriction(1.5), /*open=*/false);
  rig.fake.set_fail_init(1);
  EXPECT_FALSE(rig.stylus.Open());
  EXPECT_EQ(rig.stylus.error(), DeviceError::kInitFailed);
  // The loop was configured to start on the stylus: it is on the mouse, and says why.
  rig.loop->Tick();
  EXPECT_EQ(rig.loop->last().device, DeviceKind::kMouse);
  rig.loop->Send(Command::SelectDevice(DeviceKind::kStylus));
  rig.loop->RunTicks(10);
  EXPECT_EQ(rig.loop->last().device, DeviceKind::kMouse);
  EXPECT_EQ(rig.loop->last().notice, Notice::kDeviceNotReady);
  EXPECT_EQ(rig.fake.force_count(), 0);
}

void ErrorMidRun(unsigned code, bool drop) {
  SimulationParams p = UniformFriction(1.5);
  StylusRig rig(p);
  const Eigen::Vector2d e0(0.30, 0.0);
  ASSERT_TRUE(rig.loop->simulation().Reset(e0, engine::Mode{}));
  rig.PlaceStylus({e0.x(), e0.y(), 0});
  rig.fake.set_buttons(1);
  for (int i = 0; i < 10; ++i) rig.Step();
  // Drag the stylus through the friction so that a real force is being sent.
  rig.fake.set_hand(e0.x() * 1e3, e0.y() * 1e3 + 40.0, 0.0, 300.0);
  for (int i = 0; i < 300; ++i) rig.Step();
  ASSERT_GT(rig.loop->last().f_D_sent.norm(), 0.1);  // a real force is being sent
  ASSERT_EQ(rig.loop->last().device, DeviceKind::kStylus);
  const long frame = rig.fake.frames();
  if (drop) {
    rig.fake.drop(frame + 5, 0);
  } else {
    rig.fake.inject_error(code, frame + 5);
  }
  for (int i = 0; i < 5; ++i) rig.Step();
  const long error_frame_forces = rig.fake.force_count();
  for (int i = 0; i < 100; ++i) rig.Step();
  const Snapshot& s = rig.loop->last();
  EXPECT_EQ(s.device, DeviceKind::kMouse);
  EXPECT_EQ(s.notice, Notice::kDeviceError);
  EXPECT_NE(std::strstr(s.message, "mouse"), nullptr) << s.message;
  EXPECT_EQ(s.f_D_sent.norm(), 0.0);
  for (long i = error_frame_forces; i < rig.fake.force_count(); ++i) {
    double f[3];
    rig.fake.force(i, f);
    EXPECT_EQ(f[0] * f[0] + f[1] * f[1] + f[2] * f[2], 0.0) << i;
  }
  EXPECT_EQ(rig.fake.over_limit_forces(), 0);
}

TEST(ServoLoopStylusTest, ForceFaultMidRunGivesZeroForceAndFallsBack) {
  ErrorMidRun(hd::kExceededMaxForceImpulse, false);  // not in the vendor's recoverable class: a fault
}

// |f| of the forces the stand-in device got in frames [from, to).
std::vector<double> SentNorms(FakeHdClient& fake, long from, long to) {
  std::vector<double> n;
  for (long i = std::max(0L, from); i < to; ++i) {
    double f[3];
    fake.force(i, f);
    n.push_back(std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]));
  }
  return n;
}

// The largest fall of |f| from one frame to the next [N].
double LargestFall(const std::vector<double>& n) {
  double worst = 0;
  for (std::size_t i = 1; i < n.size(); ++i) worst = std::max(worst, n[i - 1] - n[i]);
  return worst;
}

// The sent force's fall limit: 0.1 N per 1 ms tick (ForceEnvelope::fall_rate), plus rounding [N].
const double kFallPerTick = ForceEnvelope{}.fall_rate * 1e-3 + 1e-12;

// The vendor's recoverable force errors (hduIsForceError: HD_WARM_MOTORS, HD_EXCEEDED_MAX_VELOCITY,
// HD_EXCEEDED_MAX_FORCE, HD_FORCE_ERROR): a notice, the stylus kept, the force ramps down to zero at
// 0.1 N per frame (never a step) while they last, and ramps back in (never faster than the engage ramp)
// once they clear. Checked on what reached the stand-in device, frame by frame.
void ForceErrorPausesAndResumes(unsigned code) {
  SimulationParams p = UniformFriction(1.5);
  StylusRig rig(p);
  const Eigen::Vector2d e0(0.30, 0.0);
  ASSERT_TRUE(rig.loop->simulation().Reset(e0, engine::Mode{}));
  rig.PlaceStylus({e0.x(), e0.y(), 0});
  rig.fake.set_buttons(1);
  for (int i = 0; i < 10; ++i) rig.Step();
  rig.fake.set_hand(e0.x() * 1e3, e0.y() * 1e3 + 40.0, 0.0, 300.0);  // drag through the friction
  for (int i = 0; i < 300; ++i) rig.Step();
  for (int i = 0; i < 200 && rig.loop->last().f_D_sent.norm() < 0.35; ++i) rig.Step();
  const double before = rig.loop->last().f_D_sent.norm();
  ASSERT_GE(before, 0.35) << "a force of several ticks' fall is being sent";
  const long first = rig.fake.force_count();
  const long frame = rig.fake.frames();
  rig.fake.inject_errors(code, frame + 1, frame + 60);  // paused from the second frame on
  bool saw_pause = false;
  for (int i = 0; i < 60; ++i) {
    rig.Step();
    if (rig.loop->last().notice == Notice::kForcesPaused) saw_pause = true;
  }
  EXPECT_TRUE(saw_pause);
  EXPECT_EQ(rig.loop->last().device, DeviceKind::kStylus);
  EXPECT_EQ(rig.loop->last().f_D_sent.norm(), 0.0);
  const long paused_from = rig.fake.force_count();
  double prev = 0, came_back = 0;
  bool resumed = false;
  const double step = SafetyParams{}.ramp_rate * 1e-3;
  for (int i = 0; i < 400; ++i) {
    rig.Step();
    const Snapshot& s = rig.loop->last();
    ASSERT_EQ(s.device, DeviceKind::kStylus) << s.message;
    if (s.notice == Notice::kForcesResumed) resumed = true;
    EXPECT_LE(s.f_D_sent.norm(), prev + step + 1e-12) << "tick " << i;  // ramps back, never a jump
    prev = s.f_D_sent.norm();
    if (i >= 300) came_back = std::max(came_back, prev);
  }
  EXPECT_TRUE(resumed);
  EXPECT_GT(came_back, 0.1) << "the force came back";
  EXPECT_GT(rig.fake.force_count(), paused_from);
  // What the device got: no fall above 0.1 N in a frame, before, through and after the pause; the pause
  // took the force down as a ramp (it was at `before`, several ticks' worth).
  const std::vector<double> sent = SentNorms(rig.fake, first, rig.fake.force_count());
  EXPECT_LE(LargestFall(sent), kFallPerTick) << code;
  std::size_t zero_at = 0;
  while (zero_at < sent.size() && sent[zero_at] > 0.0) ++zero_at;
  EXPECT_GE(zero_at, 3u) << code << ": the pause stepped the force down from " << before << " N";
  EXPECT_LT(zero_at, 60u) << code << ": the pause did not take the force to zero";
  EXPECT_EQ(rig.fake.over_limit_forces(), 0);
  EXPECT_EQ(rig.fake.done_returns(), 0);
}

TEST(ServoLoopStylusTest, WarmMotorsPauseAndResumeTheForcesKeepingTheStylus) {
  ForceErrorPausesAndResumes(hd::kWarmMotors);
}
TEST(ServoLoopStylusTest, ExceededMaxVelocityPausesAndResumesTheForcesKeepingTheStylus) {
  ForceErrorPausesAndResumes(hd::kExceededMaxVelocity);
}
TEST(ServoLoopStylusTest, ExceededMaxForcePausesAndResumesTheForcesKeepingTheStylus) {
  ForceErrorPausesAndResumes(hd::kExceededMaxForce);
}
TEST(ServoLoopStylusTest, ForceErrorPausesAndResumesTheForcesKeepingTheStylus) {
  ForceErrorPausesAndResumes(hd::kForceError);
}

// Warm motors are a thermal state, as the vendor's PreventWarmMotors treats them: a hand spring leans the
// stylus past a stop (the model asks for far more than the peak). HD_WARM_MOTORS comes while the peak is
// being sent (the stand-in heats its motors to the overheat temperature): from then on what reached the
// device falls to the continuous force at no more than 0.1 N a frame and stays at or below it, through the
// pause and after it, while the hand keeps leaning (the motors stay warm at the continuous force), until the
// normalised HD_MOTOR_TEMPERATURE falls below the vendor's 0.5 with the hand at rest; the pause refilled no
// peak budget. Only after that and 0.2 s more rest at low force does a new lean get the peak again.
TEST(ServoLoopStylusTest, WarmMotorsHoldTheForceAtTheContinuousForceUntilTheyHaveCooled) {
  SimulationParams p = UniformFriction(0.0);
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, -1.0, 0.8};
  const auto& arm = std::get<kinhaptics::mechanisms::SerialArm>(p.linkage);
  const double half_pi = 0.5 * mechanisms::kPi;
  StylusRig rig(p);
  const Eigen::Vector3d start = ArmPoint(arm, 0.5, half_pi);
  ASSERT_TRUE(rig.loop->simulation().Reset(start.head<2>(), engine::Mode{}));
  rig.PlaceStylus(start);
  rig.fake.set_buttons(1);
  for (int i = 0; i < 10; ++i) rig.Step();
  const Eigen::Vector3d beyond = ArmPoint(arm, 1.2, half_pi);
  const auto lean = [&] { rig.fake.set_hand(beyond.x() * 1e3, beyond.y() * 1e3, beyond.z() * 1e3, 400.0); };
  lean();
  const double cont = 0.88, peak = 3.3;
  // Up to the peak (the impact), then the warm-motors error while it is being sent.
  double peak_seen = 0;
  for (int i = 0; i < 300 && rig.loop->last().f_D_sent.norm() < 2.0; ++i) rig.Step();
  peak_seen = rig.loop->last().f_D_sent.norm();
  ASSERT_GE(peak_seen, 2.0) << "the lean never got above the continuous force";
  const long first_warm_force = rig.fake.force_count();
  const long frame = rig.fake.frames();
  rig.fake.inject_errors(hd::kWarmMotors, frame + 1, frame + 1);
  // Leaning on for 3 s: paused, resumed, at the continuous force at most once it has fallen there.
  bool saw_warm = false;
  for (int i = 0; i < 3000; ++i) {
    rig.Step();
    saw_warm = saw_warm || rig.loop->last().motors_warm;
    ASSERT_EQ(rig.loop->last().device, DeviceKind::kStylus) << rig.loop->last().message;
  }
  EXPECT_TRUE(saw_warm);
  EXPECT_TRUE(rig.stylus.MotorsWarm()) << "leaning at the continuous force keeps them warm";
  EXPECT_GT(rig.stylus.motor_temperature(), 0.5);
  std::vector<double> sent = SentNorms(rig.fake, first_warm_force, rig.fake.force_count());
  EXPECT_LE(LargestFall(sent), kFallPerTick);
  std::size_t fallen = 0;
  while (fallen < sent.size() && sent[fallen] > cont + 1e-9) ++fallen;
  EXPECT_LE(fallen, static_cast<std::size_t>((peak - cont) / 0.1) + 2) << "the fall to continuous took too long";
  double after_fall = 0;
  for (std::size_t k = fallen; k < sent.size(); ++k) after_fall = std::max(after_fall, sent[k]);
  EXPECT_LE(after_fall, cont + 1e-9) << "above the continuous force while the motors are warm";
  EXPECT_GT(sent.back(), 0.8 * cont) << "the lean goes on at the continuous force";
  // Rest (the hand lets go) until the motors have cooled: no force, the condition clears.
  rig.fake.set_buttons(0);
  int cooled_at = -1;
  for (int i = 0; i < 5000 && cooled_at < 0; ++i) {
    rig.Step();
    if (!rig.stylus.MotorsWarm()) cooled_at = i;
  }
  ASSERT_GE(cooled_at, 0) << "the motors never cooled";
  sent = SentNorms(rig.fake, first_warm_force, rig.fake.force_count());
  for (const double n : std::vector<double>(sent.begin() + static_cast<long>(fallen), sent.end())) {
    ASSERT_LE(n, cont + 1e-9);
  }
  // The peak budget refills with rest at low force after the motors have cooled: a new lean gets the peak.
  for (int i = 0; i < 300; ++i) rig.Step();
  rig.PlaceStylus(start);
  for (int i = 0; i < 200; ++i) rig.Step();
  rig.fake.set_buttons(1);
  for (int i = 0; i < 200; ++i) rig.Step();
  lean();
  double again = 0;
  for (int i = 0; i < 400; ++i) {
    rig.Step();
    again = std::max(again, rig.loop->last().f_D_sent.norm());
  }
  EXPECT_GT(again, cont + 0.5) << "the peak came back after the motors cooled and rested";
  EXPECT_EQ(rig.fake.over_limit_forces(), 0);
  EXPECT_EQ(rig.fake.nonfinite_forces(), 0);
}

// The friction's stick-slip under a stiff stand-in hand (300 N/m on a 50 g stylus, jerked to and fro)
// makes the model's force fall faster than 0.1 N in a tick; what reaches the device does not. The part
// the fall limit adds acts on the hand only: the coupler part of the force sent is the coupler force on
// the linkage.
TEST(ServoLoopStylusTest, StickSlipUnderAStiffHandNeverDropsTheSentForceFasterThanTheFallRate) {
  SimulationParams p = UniformFriction(1.5);
  StylusRig rig(p);
  const Eigen::Vector2d e0(0.30, 0.0);
  ASSERT_TRUE(rig.loop->simulation().Reset(e0, engine::Mode{}));
  rig.PlaceStylus({e0.x(), e0.y(), 0});
  rig.fake.set_buttons(1);
  for (int i = 0; i < 10; ++i) rig.Step();
  const long first = rig.fake.force_count();
  int faded = 0;
  double model_fall = 0, prev_model = 0;
  for (int i = 0; i < 3000; ++i) {
    const double y = (i / 300) % 2 == 0 ? 30.0 : 0.0;  // [mm]: the hand jerked to and fro every 0.3 s
    if (i % 300 == 0) rig.fake.set_hand(e0.x() * 1e3, e0.y() * 1e3 + y, 0.0, 300.0);
    rig.Step();
    const Snapshot& s = rig.loop->last();
    ASSERT_EQ(s.device, DeviceKind::kStylus);
    const double model = s.step.ForceOnProxy().norm();
    if (i > 0) model_fall = std::max(model_fall, prev_model - model);
    prev_model = model;
    if (s.f_D_fade.norm() > 0.0) ++faded;
    const Eigen::Vector2d coupler_sent = s.f_D_sent.head<2>() - s.f_D_fade.head<2>() - s.step.f_friction_W;
    EXPECT_NEAR((coupler_sent - s.step.f_coupler_W).norm(), 0.0, 1e-9) << "tick " << i;
  }
  EXPECT_GT(model_fall, kFallPerTick) << "the model never fell fast: the case tests nothing";
  EXPECT_GT(faded, 0);
  EXPECT_LE(LargestFall(SentNorms(rig.fake, first, rig.fake.force_count())), kFallPerTick);
  EXPECT_EQ(rig.fake.over_limit_forces(), 0);
  EXPECT_EQ(rig.fake.nonfinite_forces(), 0);
  RecordProperty("model_fall_max_n", std::to_string(model_fall));
}

TEST(ServoLoopStylusTest, DroppedDeviceMidRunGivesZeroForceAndFallsBack) { ErrorMidRun(0, true); }

// --- The loop on its own thread (also run under ThreadSanitizer: cmake --preset tsan). ---

bool WaitFor(ServoLoop& loop, Snapshot* s, const std::function<bool(const Snapshot&)>& pred, double seconds) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    loop.ReadSnapshot(s);
    if (pred(*s)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

TEST(ServoLoopThreadTest, RunsNearOneKilohertzAndPublishesSnapshots) {
  MouseDevice mouse;
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kMouse), ServoDevices{&mouse, nullptr, nullptr});
  loop.Start();
  EXPECT_TRUE(loop.running());
  Snapshot s;
  std::uint64_t last_tick = 0;
  for (int i = 0; i < 60; ++i) {  // the GUI's side: cursor in, snapshots out
    mouse.SetCursor({0.30, 0.001 * i}, true);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    if (loop.ReadSnapshot(&s)) {
      EXPECT_GE(s.tick, last_tick);
      last_tick = s.tick;
    }
  }
  ASSERT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.stats.rate_hz > 0; }, 2.0));
  loop.Stop();
  EXPECT_FALSE(loop.running());
  EXPECT_TRUE(s.running_thread);
  // A loop that did not sleep would run far faster, one that missed deadlines far slower.
  EXPECT_GT(s.stats.rate_hz, 500.0);
  EXPECT_LT(s.stats.rate_hz, 1100.0);
  EXPECT_GT(s.stats.period.count, 500u);
  EXPECT_NEAR(s.stats.period.p50, 1e-3, 2e-4);
}

TEST(ServoLoopThreadTest, CommandsReachTheRunningLoop) {
  MouseDevice mouse;
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kMouse), ServoDevices{&mouse, nullptr, nullptr});
  loop.Start();
  ASSERT_TRUE(loop.Send(Command::SetForceFeedback(false)));
  ASSERT_TRUE(loop.Send(Command::SetParams(UniformFriction(0.4))));
  Snapshot s;
  EXPECT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return !x.force_feedback && x.params.friction.c == 0.4; }, 2.0));
  ASSERT_TRUE(loop.Send(Command::SelectDevice(DeviceKind::kScripted)));  // absent: refused with a notice
  EXPECT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.notice == Notice::kDeviceNotReady; }, 2.0));
  loop.Stop();
  EXPECT_EQ(s.device, DeviceKind::kMouse);
}

TEST(ServoLoopThreadTest, StylusOnTheFakeSchedulerThreadWithTheLoopThread) {
  FakeHdClient fake;  // automatic: the fake's own 1 kHz scheduler thread calls the device's callback
  MouseDevice mouse;
  OpenHapticsDevice stylus(StylusRig::Params());
  ASSERT_TRUE(stylus.Open());
  const Eigen::Vector2d e0(0.30, 0.0);
  fake.set_hand(e0.x() * 1e3, e0.y() * 1e3, 0.0, 0.0);
  ServoLoopConfig c = ConfigFor(UniformFriction(1.5), DeviceKind::kStylus);
  ServoLoop loop(c, ServoDevices{&mouse, nullptr, &stylus});
  ASSERT_TRUE(loop.simulation().Reset(e0, engine::Mode{}));
  loop.Start();
  fake.set_buttons(1);
  fake.set_hand(e0.x() * 1e3, e0.y() * 1e3 + 30.0, 2.0, 300.0);
  Snapshot s;
  EXPECT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.engaged && x.f_D_sent.norm() > 0.1; }, 3.0))
      << "device " << ToString(s.device) << " error " << ToString(s.device_error) << " engaged " << s.engaged
      << " engage " << ToString(s.engage) << " command " << s.f_D_command.transpose() << " ticks " << s.tick
      << " p_D " << s.p_D.transpose() << " notice " << s.message;
  fake.drop(fake.frames() + 20, 0);
  EXPECT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.device == DeviceKind::kMouse; }, 3.0));
  loop.Stop();
  EXPECT_EQ(s.notice, Notice::kDeviceError);
  stylus.Close();
  EXPECT_EQ(fake.over_limit_forces(), 0);
  EXPECT_EQ(fake.nonfinite_forces(), 0);
  EXPECT_LE(fake.max_force_norm(), 3.3);
}

TEST(ServoLoopStylusTest, TicksInsideTheHdCallbackWithNoAddedLatency) {
  FakeHdClient fake;
  fake.set_manual(1);  // this thread runs the HD frames, hence the ticks
  MouseDevice mouse;
  OpenHapticsDevice stylus(StylusRig::Params());
  ASSERT_TRUE(stylus.Open());
  ServoLoopConfig c = ConfigFor(UniformFriction(1.5), DeviceKind::kStylus);
  c.scheduler_stall_timeout = 5.0;  // frames come when this test runs them
  ServoLoop loop(c, ServoDevices{&mouse, nullptr, &stylus});
  const Eigen::Vector2d e0(0.30, 0.0);
  ASSERT_TRUE(loop.simulation().Reset(e0, engine::Mode{}));
  fake.set_hand(e0.x() * 1e3, e0.y() * 1e3, 0.0, 0.0);
  fake.set_buttons(1);
  loop.Start(LoopClock::kDeviceScheduler);
  Snapshot s;
  int compared = 0;
  for (int i = 0; i < 400; ++i) {
    fake.set_hand(e0.x() * 1e3, e0.y() * 1e3 + 0.05 * i, 0.3, 0.0);  // 0.05 m/s through the friction
    fake.run_frames(1);
    ASSERT_TRUE(loop.ReadSnapshot(&s));  // one tick per frame
    ASSERT_EQ(s.tick, static_cast<std::uint64_t>(i + 1));
    double f[3], p_mm[3];
    fake.force(fake.force_count() - 1, f);
    fake.position(p_mm);
    // The force sent in this frame is the one this frame's tick computed, from this frame's position.
    EXPECT_NEAR((Eigen::Vector3d(f[0], f[1], f[2]) - s.f_D_sent).norm(), 0.0, kForceTol);
    EXPECT_NEAR((Eigen::Vector3d(p_mm[0], p_mm[1], p_mm[2]) * 1e-3 - s.p_D).norm(), 0.0, 1e-12);
    compared += s.f_D_sent.norm() > 0.1 ? 1 : 0;
  }
  EXPECT_EQ(s.clock, LoopClock::kDeviceScheduler);
  EXPECT_GT(compared, 100);
  loop.Stop();
  const long after_stop = fake.force_count();
  // Hook removed, zero written: no tick runs, and the callback takes the force down to zero at 0.1 N a frame
  // (the device's own fall limit; not a fault, so not a cut), never back up.
  fake.run_frames(40);
  const std::vector<double> sent = SentNorms(fake, after_stop - 1, fake.force_count());
  EXPECT_LE(LargestFall(sent), kFallPerTick);
  for (std::size_t i = 1; i < sent.size(); ++i) EXPECT_LE(sent[i], sent[i - 1]) << i;
  EXPECT_EQ(sent.back(), 0.0);
  loop.ReadSnapshot(&s);
  EXPECT_EQ(s.tick, 400u);
}

void SchedulerModeFallback(bool silent) {
  FakeHdClient fake;  // automatic 1 kHz scheduler thread
  MouseDevice mouse;
  OpenHapticsDevice stylus(StylusRig::Params());
  ASSERT_TRUE(stylus.Open());
  const Eigen::Vector2d e0(0.30, 0.0);
  fake.set_hand(e0.x() * 1e3, e0.y() * 1e3, 0.0, 0.0);
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kStylus), ServoDevices{&mouse, nullptr, &stylus});
  ASSERT_TRUE(loop.simulation().Reset(e0, engine::Mode{}));
  loop.Start(LoopClock::kDeviceScheduler);
  fake.set_buttons(1);
  fake.set_hand(e0.x() * 1e3, e0.y() * 1e3 + 30.0, 0.0, 300.0);
  Snapshot s;
  ASSERT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.engaged && x.f_D_sent.norm() > 0.1; }, 3.0));
  EXPECT_EQ(s.clock, LoopClock::kDeviceScheduler);
  fake.drop(fake.frames() + 10, silent ? 1 : 0);
  EXPECT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.device == DeviceKind::kMouse; }, 3.0));
  const std::uint64_t tick_at_fallback = s.tick;
  EXPECT_TRUE(WaitFor(loop, &s, [&](const Snapshot& x) { return x.tick > tick_at_fallback + 50; }, 3.0));
  loop.Stop();
  EXPECT_EQ(s.notice, Notice::kDeviceError);
  EXPECT_EQ(s.clock, LoopClock::kOwnThread);  // the loop's own clock took over
  stylus.Close();
  EXPECT_EQ(fake.over_limit_forces(), 0);
  EXPECT_EQ(fake.nonfinite_forces(), 0);
}

// A 250 ms gap in the HD scheduler with no error (a loaded machine): the stylus stays, and the force
// goes on after it from what was sent before, never rising faster than the engage ramp nor falling faster
// than 0.1 N a tick (the fall limit also holds the friction proxy's stick-slip under the fake's 300 N/m
// hand, which can drop the model's force 0.3 N in a frame).
TEST(ServoLoopThreadTest, ASchedulerGapWithoutAnErrorKeepsTheStylus) {
  for (const LoopClock clock : {LoopClock::kDeviceScheduler, LoopClock::kOwnThread}) {
    FakeHdClient fake;  // automatic 1 kHz scheduler thread
    MouseDevice mouse;
    OpenHapticsDevice stylus(StylusRig::Params());
    ASSERT_TRUE(stylus.Open());
    const Eigen::Vector2d e0(0.30, 0.0);
    fake.set_hand(e0.x() * 1e3, e0.y() * 1e3, 0.0, 0.0);
    ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kStylus), ServoDevices{&mouse, nullptr, &stylus});
    ASSERT_TRUE(loop.simulation().Reset(e0, engine::Mode{}));
    loop.Start(clock);
    fake.set_buttons(1);
    fake.set_hand(e0.x() * 1e3, e0.y() * 1e3 + 30.0, 0.0, 300.0);
    Snapshot s;
    ASSERT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.engaged && x.f_D_sent.norm() > 0.1; }, 3.0));
    const long gap_frame = fake.frames() + 20;
    fake.gap(gap_frame, 250);
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    ASSERT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.f_D_sent.norm() > 0.1; }, 3.0));
    loop.Stop();
    EXPECT_EQ(s.device, DeviceKind::kStylus) << s.message;
    EXPECT_EQ(stylus.error(), DeviceError::kNone);
    // The frames after the gap: the force goes on from what was sent before it, rising no faster than the
    // engage ramp, and, across the gap too, never falling by more than 0.1 N a frame (in the scheduler's
    // clock a frame is a tick; on the loop's own clock the callback's own fall limit holds it per frame).
    const long n = fake.force_count();
    double prev = -1;
    for (long i = gap_frame; i < n; ++i) {
      double f[3];
      fake.force(i, f);
      const double norm = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
      if (prev >= 0) {
        EXPECT_LE(norm, std::max(prev, 0.0) + SafetyParams{}.ramp_rate * 1e-3 * 2 + 1e-9) << "frame " << i;
      }
      prev = norm;
    }
    const std::vector<double> sent = SentNorms(fake, gap_frame - 200, n);
    EXPECT_LE(LargestFall(sent), kFallPerTick) << (clock == LoopClock::kDeviceScheduler ? "scheduler clock" : "own clock");
    stylus.Close();
    EXPECT_EQ(fake.over_limit_forces(), 0);
    EXPECT_EQ(fake.done_returns(), 0);
  }
}

TEST(ServoLoopThreadTest, SchedulerModeFallsBackToTheMouseOnADeviceError) { SchedulerModeFallback(false); }
TEST(ServoLoopThreadTest, SchedulerModeFallsBackToTheMouseOnAStall) { SchedulerModeFallback(true); }

// A force device that makes every tick miss its deadline.
class SlowDevice final : public TestForceDevice {
 public:
  bool Read(DeviceState* s) override {
    std::this_thread::sleep_for(std::chrono::microseconds(2500));
    s->buttons = 1;
    return true;
  }
};

TEST(ServoLoopThreadTest, RepeatedDeadlineMissesFallBackToTheMouse) {
  MouseDevice mouse;
  SlowDevice slow;
  ServoLoop loop(ConfigFor(UniformFriction(1.5), DeviceKind::kScripted), ServoDevices{&mouse, &slow, nullptr});
  loop.Start();
  Snapshot s;
  EXPECT_TRUE(WaitFor(loop, &s, [](const Snapshot& x) { return x.notice == Notice::kDeadlineMisses; }, 3.0));
  loop.Stop();
  EXPECT_EQ(s.device, DeviceKind::kMouse);
  EXPECT_GE(s.stats.overruns, 5u);
  EXPECT_EQ(s.f_D_sent.norm(), 0.0);
}

}  // namespace
}  // namespace kinhaptics::haptics
