// Tests the servo loop with the OpenHaptics stylus through the stand-in HD library, stepped by hand (manual
// fake scheduler) or inside the HD callback: axes, units, limits, faults, force pauses and the fallback.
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

TEST(ServoLoopStylusTest, ForcesReachTheDeviceInNewtonsWithAxesMapped) {
  SimulationParams p = UniformFriction(0.0);
  std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[0] = {true, -1.0, 0.8};
  StylusRig rig(p);
  const double half_pi = 0.5 * mechanisms::kPi;
  const Eigen::Vector3d stop = ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.8, half_pi);
  // Tangent of increasing theta1 at the stop: pushing along it pushes into the stop.
  const Eigen::Vector3d tangent =
      (ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.8 + 1e-6, half_pi) - stop).normalized();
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
  ASSERT_TRUE(rig.loop->simulation().Reset(
      ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.5, half_pi).head<2>(), engine::Mode{}));
  rig.PlaceStylus(ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 0.5, half_pi));
  rig.fake.set_buttons(1);
  for (int i = 0; i < 10; ++i) rig.Step();
  // A hand spring drives the fake stylus deep past the stop and out of the plane: the rendering asks for
  // far more than the device's 3.3 N peak, 0.88 N continuous.
  const Eigen::Vector3d beyond =
      ArmPoint(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), 1.2, half_pi) + Eigen::Vector3d(0, 0, 0.03);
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

}  // namespace
}  // namespace kinhaptics::haptics
