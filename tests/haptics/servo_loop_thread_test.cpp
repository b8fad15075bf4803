// Tests the servo loop on its own thread and inside a device's scheduler (also run under ThreadSanitizer:
// cmake --preset tsan): rates, commands and snapshots across threads, the scheduler fallbacks and the
// deadline-miss fallback, and real time at any dt (sub-steps per wake, the behind flag).
#include "servo_loop_test_util.h"

#include <gtest/gtest.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <thread>
#include <vector>

namespace kinhaptics::haptics {
namespace {

using namespace servo_test;  // the helpers these tests share (servo_loop_test_util.h)
using engine::SimulationParams;
using mechanisms::RenderingMode;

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
  ASSERT_TRUE(WaitFor(
      loop, &s, [](const Snapshot& x) { return x.stats.rate_hz > 0; }, 2.0));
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
  EXPECT_TRUE(WaitFor(
      loop, &s, [](const Snapshot& x) { return !x.force_feedback && x.params.friction.c == 0.4; }, 2.0));
  ASSERT_TRUE(loop.Send(Command::SelectDevice(DeviceKind::kScripted)));  // absent: refused with a notice
  EXPECT_TRUE(WaitFor(
      loop, &s, [](const Snapshot& x) { return x.notice == Notice::kDeviceNotReady; }, 2.0));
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
  EXPECT_TRUE(WaitFor(
      loop, &s, [](const Snapshot& x) { return x.engaged && x.f_D_sent.norm() > 0.1; }, 3.0))
      << "device " << ToString(s.device) << " error " << ToString(s.device_error) << " engaged " << s.engaged
      << " engage " << ToString(s.engage) << " command " << s.f_D_command.transpose() << " ticks " << s.tick << " p_D "
      << s.p_D.transpose() << " notice " << s.message;
  fake.drop(fake.frames() + 20, 0);
  EXPECT_TRUE(WaitFor(
      loop, &s, [](const Snapshot& x) { return x.device == DeviceKind::kMouse; }, 3.0));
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
  ASSERT_TRUE(WaitFor(
      loop, &s, [](const Snapshot& x) { return x.engaged && x.f_D_sent.norm() > 0.1; }, 3.0));
  EXPECT_EQ(s.clock, LoopClock::kDeviceScheduler);
  fake.drop(fake.frames() + 10, silent ? 1 : 0);
  EXPECT_TRUE(WaitFor(
      loop, &s, [](const Snapshot& x) { return x.device == DeviceKind::kMouse; }, 3.0));
  const std::uint64_t tick_at_fallback = s.tick;
  EXPECT_TRUE(WaitFor(
      loop, &s, [&](const Snapshot& x) { return x.tick > tick_at_fallback + 50; }, 3.0));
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
    ASSERT_TRUE(WaitFor(
        loop, &s, [](const Snapshot& x) { return x.engaged && x.f_D_sent.norm() > 0.1; }, 3.0));
    const long gap_frame = fake.frames() + 20;
    fake.gap(gap_frame, 250);
    std::this_thread::sleep_for(std::chrono::milliseconds(700));
    ASSERT_TRUE(WaitFor(
        loop, &s, [](const Snapshot& x) { return x.f_D_sent.norm() > 0.1; }, 3.0));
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
    EXPECT_LE(LargestFall(sent), kFallPerTick)
        << (clock == LoopClock::kDeviceScheduler ? "scheduler clock" : "own clock");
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
  EXPECT_TRUE(WaitFor(
      loop, &s, [](const Snapshot& x) { return x.notice == Notice::kDeadlineMisses; }, 3.0));
  loop.Stop();
  EXPECT_EQ(s.device, DeviceKind::kMouse);
  EXPECT_GE(s.stats.overruns, 5u);
  EXPECT_EQ(s.f_D_sent.norm(), 0.0);
}

// --- Real time at any dt: a wake at most every millisecond runs the ticks of one wake period, within its
// budget; the ticks cut are counted and the loop says it is behind. ---

TEST(ServoLoopRealTimeTest, SubstepsPerWakeFillOneMillisecondAndAreOneFromAMillisecondUp) {
  EXPECT_EQ(SubstepsPerWake(1e-3), 1);
  EXPECT_EQ(SubstepsPerWake(2e-3), 1);
  EXPECT_EQ(SubstepsPerWake(5e-4), 2);
  EXPECT_EQ(SubstepsPerWake(3e-4), 4);  // ceil: a wake of 1.2 ms, never more than 1 kHz
  EXPECT_EQ(SubstepsPerWake(1e-4), 10);
  EXPECT_EQ(SubstepsPerWake(1e-5), 100);
}

// A mouse-like device (no force) whose Read spins for spin_us of CPU: a tick that costs that much.
class SpinningDevice final : public Device {
 public:
  explicit SpinningDevice(double spin_us) : spin_ns_(static_cast<std::int64_t>(spin_us * 1e3)) {}
  bool Open() override { return true; }
  void Close() override {}
  DeviceKind kind() const override { return DeviceKind::kScripted; }
  const DeviceInfo& info() const override { return info_; }
  bool Read(DeviceState* s) override {
    const auto until = std::chrono::steady_clock::now() + std::chrono::nanoseconds(spin_ns_);
    while (std::chrono::steady_clock::now() < until) {
    }
    s->p_D = {0.30, 0.0, 0.0};
    s->buttons = 0;
    return true;
  }
  bool WriteForce(const Eigen::Vector3d&) override { return true; }
  DeviceError error() const override { return DeviceError::kNone; }

 private:
  DeviceInfo info_;
  std::int64_t spin_ns_;
};

// CPU time of the whole process [s].
double ProcessCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct RealTimeRun {
  Snapshot first, last;  // after the warm-up, and at the end
  double wall = 0, cpu = 0;
};

// Runs the loop on its own thread for a 0.3 s warm-up, then `seconds` more, on device (mouse when null).
RealTimeRun RunFor(double dt, Device* device, double seconds, double wake_budget = 0.4) {
  MouseDevice mouse;
  SimulationParams p = UniformFriction(1.5);
  p.dt = dt;
  ServoLoopConfig c = ConfigFor(p, device ? DeviceKind::kScripted : DeviceKind::kMouse);
  c.period = dt;
  c.wake_budget = wake_budget;
  ServoLoop loop(c, ServoDevices{&mouse, device, nullptr});
  mouse.SetCursor({0.30, 0.0}, true);
  loop.Start();
  RealTimeRun r;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(WaitFor(
      loop, &r.first, [](const Snapshot& x) { return x.stats.wakes > 0; }, 1.0));
  const auto t0 = std::chrono::steady_clock::now();
  const double cpu0 = ProcessCpuSeconds();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  r.cpu = ProcessCpuSeconds() - cpu0;
  r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(WaitFor(
      loop, &r.last, [](const Snapshot&) { return true; }, 1.0));
  loop.Stop();
  return r;
}

TEST(ServoLoopRealTimeTest, AtATenthOfAMillisecondEachWakeRunsTenTicksAndKeepsRealTime) {
  // The whole wake period as budget (0.9): ten ticks of the serial arm fit with room under a sanitizer too.
  const RealTimeRun r = RunFor(1e-4, nullptr, 1.0, 0.9);
  const LoopStats& st = r.last.stats;
  EXPECT_EQ(st.substeps_per_wake, 10);
  const double wakes = static_cast<double>(st.wakes - r.first.stats.wakes);
  const double ticks = static_cast<double>(st.ticks - r.first.stats.ticks);
  // A wake preempted by the rest of a busy machine may be cut; hardly any are.
  EXPECT_LE(static_cast<double>(st.substeps_cut - r.first.stats.substeps_cut), 0.01 * ticks);
  EXPECT_FALSE(st.behind);
  // Simulated time keeps wall time (deadlines missed under load lose a wake's worth each: a few percent).
  EXPECT_GT(st.realtime_factor, 0.8);
  EXPECT_LT(st.realtime_factor, 1.05);
  EXPECT_NEAR(ticks, 10.0 * wakes, 10.0);  // within one wake (the snapshot is the last wake's)
  EXPECT_GT(wakes / r.wall, 500.0);        // about 1 kHz of wakes, not 10 kHz
  EXPECT_LT(wakes / r.wall, 1100.0);
}

TEST(ServoLoopRealTimeTest, AtOneMillisecondEachWakeIsOneTickInRealTime) {
  const RealTimeRun r = RunFor(1e-3, nullptr, 0.6);
  const LoopStats& st = r.last.stats;
  EXPECT_EQ(st.substeps_per_wake, 1);
  EXPECT_EQ(st.substeps_cut, 0u);  // a wake runs at least one tick: nothing to cut
  EXPECT_FALSE(st.behind);
  EXPECT_EQ(st.ticks, st.wakes);
  EXPECT_GT(st.realtime_factor, 0.8);
  EXPECT_LT(st.realtime_factor, 1.05);
}

TEST(ServoLoopRealTimeTest, TicksTooSlowForTheirDtAreCutPerWakeTheThreadSleepsAndSaysItIsBehind) {
  // dt = 1e-5 s: a wake owes 100 ticks of 40 us each (4 ms of work per 1 ms of real time).
  SpinningDevice slow(40.0);
  const RealTimeRun r = RunFor(1e-5, &slow, 1.0);
  const LoopStats& st = r.last.stats;
  EXPECT_EQ(st.substeps_per_wake, 100);
  EXPECT_TRUE(st.behind);
  EXPECT_GT(st.substeps_cut, 0u);
  const double wakes = static_cast<double>(st.wakes - r.first.stats.wakes);
  const double ticks = static_cast<double>(st.ticks - r.first.stats.ticks);
  // Each wake stops at its budget (0.4 ms: about ten 40 us ticks, one over at most), so it sleeps.
  EXPECT_LE(ticks / wakes, 12.0);
  EXPECT_GE(ticks / wakes, 1.0);
  EXPECT_GT(wakes / r.wall, 500.0);
  EXPECT_LT(wakes / r.wall, 1100.0);
  // The loop's thread used about the budget of one core, not the whole core.
  EXPECT_LT(r.cpu / r.wall, 0.6);
  // Slower than real time, and said so: about 0.1x (ten ticks of 1e-5 s per millisecond; fewer under a
  // sanitizer, never below the one tick a wake always runs).
  EXPECT_GT(st.realtime_factor, 0.009);
  EXPECT_LT(st.realtime_factor, 0.2);
}

TEST(ServoLoopRealTimeTest, RefusesAWakeBudgetOutsideZeroToOne) {
  MouseDevice mouse;
  for (const double b : {0.0, 1.0, -0.5, std::nan("")}) {
    ServoLoopConfig c = ConfigFor(UniformFriction(1.5), DeviceKind::kMouse);
    c.wake_budget = b;
    EXPECT_THROW(ServoLoop(c, ServoDevices{&mouse, nullptr, nullptr}), std::invalid_argument) << b;
  }
}

}  // namespace
}  // namespace kinhaptics::haptics
