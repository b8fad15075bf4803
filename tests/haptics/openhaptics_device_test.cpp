// Tests openhaptics_device.cpp against the stand-in HD library: the HDAPI call sequence, units (mm -> m),
// nominal limits, the velocity estimate, forces in newtons never above the limit or non-finite, and faults
// (missing library, init failure, an error mid-run, a dropped device) ending in zero force and an error code.
#include "kinhaptics/haptics/openhaptics_device.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <thread>

#include "fake_hd_client.h"

namespace kinhaptics::haptics {
namespace {

constexpr double kTol = 1e-12;  // exact unit conversions

OpenHapticsParams FakeParams() {
  OpenHapticsParams p;
  p.library = FakeHdClient::Path();
  return p;
}

TEST(OpenHapticsDeviceTest, OpensWithTheHdapiCallSequence) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open()) << ToString(dev.error());
  EXPECT_EQ(dev.error(), DeviceError::kNone);
  const int init = fake.call_index("hdInitDevice(default)");
  const int enable = fake.call_index("hdEnable(HD_FORCE_OUTPUT)");
  const int schedule = fake.call_index("hdScheduleAsynchronous");
  const int start = fake.call_index("hdStartScheduler");
  ASSERT_GE(init, 0);
  EXPECT_LT(init, enable);
  EXPECT_LT(enable, schedule);
  EXPECT_LT(schedule, start);
  EXPECT_EQ(fake.last_priority(), 0xffff);  // HD_MAX_SCHEDULER_PRIORITY
  // Nominal limits read from the device (the fake: 3.3 N, 0.88 N, 1.26 N/mm, 160 x 120 x 70 mm centred on
  // (0, 10, 0) mm).
  EXPECT_NEAR(dev.info().max_peak_force, 3.3, kTol);
  EXPECT_NEAR(dev.info().max_continuous_force, 0.88, kTol);
  EXPECT_NEAR(dev.info().max_stiffness, 1260.0, 1e-9);
  EXPECT_NEAR(dev.info().workspace[0], 0.16, kTol);
  EXPECT_NEAR(dev.info().workspace[1], 0.12, kTol);
  EXPECT_NEAR(dev.info().workspace[2], 0.07, kTol);
  EXPECT_NEAR(dev.info().workspace_centre[0], 0.0, kTol);
  EXPECT_NEAR(dev.info().workspace_centre[1], 0.01, kTol);
  EXPECT_NEAR(dev.info().workspace_centre[2], 0.0, kTol);
  fake.run_frames(10);
  EXPECT_EQ(dev.frames(), 10u);
  EXPECT_EQ(fake.protocol_errors(), 0);  // every get/set inside hdBeginFrame / hdEndFrame
  dev.Close();
  EXPECT_LT(start, fake.call_index("hdStopScheduler"));
  EXPECT_LT(fake.call_index("hdStopScheduler"), fake.call_index("hdUnschedule"));
  EXPECT_LT(fake.call_index("hdUnschedule"), fake.call_index("hdDisableDevice"));
  EXPECT_EQ(dev.error(), DeviceError::kNotOpen);
}

TEST(OpenHapticsDeviceTest, ReadsMillimetresAsMetresAndButtons) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open());
  fake.set_hand(12.0, -34.0, 5.0, 0.0);  // placed, not sprung [mm]
  fake.set_buttons(1);
  fake.run_frames(1);
  DeviceState s;
  ASSERT_TRUE(dev.Read(&s));
  EXPECT_NEAR(s.p_D.x(), 0.012, kTol);
  EXPECT_NEAR(s.p_D.y(), -0.034, kTol);
  EXPECT_NEAR(s.p_D.z(), 0.005, kTol);
  EXPECT_EQ(s.buttons, 1u);
}

TEST(OpenHapticsDeviceTest, VelocityEstimateConvergesToTheTrueSpeed) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open());
  DeviceState s;
  for (int i = 0; i < 200; ++i) {
    fake.set_hand(0.1 * i, 0.0, 0.0, 0.0);  // 0.1 mm per 1 ms frame = 0.1 m/s along x
    fake.run_frames(1);
    ASSERT_TRUE(dev.Read(&s));
  }
  EXPECT_NEAR(s.v_D.x(), 0.1, 1e-6);
  EXPECT_NEAR(s.v_D.y(), 0.0, 1e-12);
}

TEST(OpenHapticsDeviceTest, SendsForcesInNewtonsClampedToThePeak) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open());
  ASSERT_TRUE(dev.WriteForce({0.5, -0.25, 0.1}));
  fake.run_frames(1);
  double f[3];
  fake.force(fake.force_count() - 1, f);
  EXPECT_NEAR(f[0], 0.5, kTol);
  EXPECT_NEAR(f[1], -0.25, kTol);
  EXPECT_NEAR(f[2], 0.1, kTol);
  ASSERT_TRUE(dev.WriteForce({100.0, 0.0, 0.0}));  // a bug upstream: the callback still clamps
  fake.run_frames(1);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  ASSERT_TRUE(dev.WriteForce({nan, 0.0, 0.0}));
  fake.run_frames(1);
  EXPECT_LE(fake.max_force_norm(), 3.3 + kTol);
  EXPECT_EQ(fake.over_limit_forces(), 0);
  EXPECT_EQ(fake.nonfinite_forces(), 0);
  fake.force(fake.force_count() - 1, f);
  EXPECT_EQ(f[0], 0.0);
  EXPECT_EQ(dev.error(), DeviceError::kNone);
}

TEST(OpenHapticsDeviceTest, MissingLibraryFailsCleanly) {
  OpenHapticsParams p;
  p.library = "/nonexistent/libHD.so";
  OpenHapticsDevice dev(p);
  EXPECT_FALSE(dev.Open());
  EXPECT_EQ(dev.error(), DeviceError::kLibraryNotFound);
  DeviceState s;
  EXPECT_FALSE(dev.Read(&s));
  EXPECT_FALSE(dev.WriteForce({1, 0, 0}));
}

TEST(OpenHapticsDeviceTest, LibraryPathComesFromParamsThenEnvThenDefault) {
  OpenHapticsParams p;
  p.library = "/a/libHD.so";
  EXPECT_EQ(ResolveHdLibraryPath(p), "/a/libHD.so");
  p.library.clear();
  ::setenv("KINHAPTICS_HD_LIBRARY", "/b/libHD.so", 1);
  EXPECT_EQ(ResolveHdLibraryPath(p), "/b/libHD.so");
  ::unsetenv("KINHAPTICS_HD_LIBRARY");
  EXPECT_EQ(ResolveHdLibraryPath(p), "libHD.so");
}

TEST(OpenHapticsDeviceTest, InitFailureReportsAndStartsNothing) {
  FakeHdClient fake;
  fake.set_fail_init(1);
  OpenHapticsDevice dev(FakeParams());
  EXPECT_FALSE(dev.Open());
  EXPECT_EQ(dev.error(), DeviceError::kInitFailed);
  EXPECT_EQ(dev.last_hd_error(), hd::kDeviceFault);
  EXPECT_EQ(fake.call_count("hdStartScheduler"), 0);
  EXPECT_EQ(fake.call_count("hdEnable(HD_FORCE_OUTPUT)"), 0);
}

TEST(OpenHapticsDeviceTest, InitFailureFromTheEnvironment) {
  FakeHdClient fake;
  ::setenv("FAKEHD_FAIL_INIT", "1", 1);
  OpenHapticsDevice dev(FakeParams());
  EXPECT_FALSE(dev.Open());
  ::unsetenv("FAKEHD_FAIL_INIT");
  EXPECT_EQ(dev.error(), DeviceError::kInitFailed);
}

// HD_EXCEEDED_MAX_FORCE_IMPULSE is not in the vendor's recoverable class (hduIsForceError): a fault.
TEST(OpenHapticsDeviceTest, ErrorMidRunZeroesTheForce) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open());
  fake.inject_error(hd::kExceededMaxForceImpulse, 5);
  dev.WriteForce({0.4, 0, 0});
  fake.run_frames(5);
  EXPECT_EQ(dev.error(), DeviceError::kForceError);
  EXPECT_EQ(dev.last_hd_error(), hd::kExceededMaxForceImpulse);
  EXPECT_FALSE(dev.WriteForce({0.4, 0, 0}));
  DeviceState s;
  EXPECT_FALSE(dev.Read(&s));
  const long before = fake.force_count();
  fake.run_frames(3);
  for (long i = before; i < fake.force_count(); ++i) {
    double f[3];
    fake.force(i, f);
    EXPECT_EQ(std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]), 0.0) << i;
  }
}

// The vendor's recoverable force errors pause the forces while they last; the device stays usable and the
// forces come back once force_error_clear_frames frames pass without one.
TEST(OpenHapticsDeviceTest, ForceErrorsPauseTheForcesAndTheyResume) {
  for (const HDerror code : {hd::kWarmMotors, hd::kExceededMaxVelocity, hd::kExceededMaxForce, hd::kForceError}) {
    FakeHdClient fake;
    fake.set_manual(1);
    OpenHapticsParams p = FakeParams();
    OpenHapticsDevice dev(p);
    ASSERT_TRUE(dev.Open());
    ASSERT_TRUE(dev.WriteForce({0.4, 0, 0}));
    fake.run_frames(5);
    fake.inject_errors(code, 6, 40);  // the condition lasts 35 frames
    const long from = fake.force_count();
    fake.run_frames(36);
    EXPECT_TRUE(dev.ForcesPaused()) << code;
    EXPECT_EQ(dev.error(), DeviceError::kNone) << code;
    EXPECT_EQ(dev.last_hd_error(), code);
    DeviceState s;
    EXPECT_TRUE(dev.Read(&s));
    EXPECT_TRUE(dev.WriteForce({0.4, 0, 0}));
    fake.run_frames(p.force_error_clear_frames - 2);  // one clean frame came with the 36
    EXPECT_TRUE(dev.ForcesPaused()) << code;
    // From the frame after the first error the force ramps down, 0.1 N a frame (0.4 N: 4 frames), although
    // 0.4 N is still asked for, then stays at zero while the pause lasts.
    const double per_frame = p.pause_fall_rate / p.nominal_rate_hz;
    for (long i = from + 1; i < fake.force_count(); ++i) {
      double f[3];
      fake.force(i, f);
      const double want = std::max(0.0, 0.4 - per_frame * static_cast<double>(i - from));
      EXPECT_NEAR(f[0], want, 1e-12) << code << " frame " << i;
    }
    fake.run_frames(2);
    EXPECT_FALSE(dev.ForcesPaused()) << code;
    double f[3];
    fake.force(fake.force_count() - 1, f);
    EXPECT_EQ(f[0], 0.4) << code;
    EXPECT_EQ(dev.force_pauses(), 1u);
    EXPECT_EQ(fake.done_returns(), 0);
    EXPECT_EQ(fake.protocol_errors(), 0);
  }
}

// Scheduler errors end the callback with HD_CALLBACK_DONE (the examples' hduIsSchedulerError rule), and
// nothing is called on the device after it but the shutdown.
TEST(OpenHapticsDeviceTest, CommErrorEndsTheCallbackWithDone) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open());
  fake.drop(3, 0);  // HD_COMM_ERROR from frame 3 on
  fake.run_frames(50);
  EXPECT_EQ(dev.error(), DeviceError::kCommError);
  EXPECT_EQ(fake.done_returns(), 1);
  EXPECT_EQ(fake.frames(), 3);  // the scheduler called the callback no more
  EXPECT_EQ(dev.frames(), 3u);
  dev.Close();
  EXPECT_EQ(fake.calls_after_done(), 0);
  EXPECT_GE(fake.call_index("hdStopScheduler"), 0);
  EXPECT_GE(fake.call_index("hdDisableDevice"), 0);
  EXPECT_EQ(fake.protocol_errors(), 0);
}

TEST(OpenHapticsDeviceTest, DroppedDeviceReportsACommError) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open());
  fake.drop(3, 0);
  fake.run_frames(4);
  EXPECT_EQ(dev.error(), DeviceError::kCommError);
  EXPECT_EQ(dev.last_hd_error(), hd::kCommError);
}

// A reconnect after a drop: Close() keeps the library loaded (the fake's state survives: no reload of the
// vendor's library at run time), Open() initializes the device again, and frames and forces flow again with
// no stale reading from before the drop.
TEST(OpenHapticsDeviceTest, ReconnectAfterADropReinitializesWithoutReloadingTheLibrary) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open());
  fake.set_hand(10.0, 20.0, 0.0, 0.0);
  fake.set_buttons(1);
  fake.run_frames(5);
  fake.drop(fake.frames() + 2, 0);
  fake.run_frames(5);
  ASSERT_EQ(dev.error(), DeviceError::kCommError);
  dev.Close();
  EXPECT_GE(fake.call_index("hdDisableDevice"), 0);
  const long frames_before = fake.frames();  // the fake was not unloaded: its counters go on
  fake.set_buttons(0);
  ASSERT_TRUE(dev.Open()) << ToString(dev.error());
  EXPECT_EQ(dev.error(), DeviceError::kNone);
  EXPECT_EQ(fake.call_count("hdInitDevice(default)"), 2);
  EXPECT_EQ(fake.frames(), frames_before);
  // No stale frame: before the first new HD frame, the reading is at rest with the button up.
  DeviceState s;
  dev.Read(&s);
  EXPECT_EQ(s.buttons, 0u);
  fake.run_frames(10);
  EXPECT_EQ(dev.frames(), 10u);
  ASSERT_TRUE(dev.Read(&s));
  EXPECT_NEAR(s.p_D.x(), 0.010, 1e-12);
  EXPECT_EQ(s.buttons, 0u);
  EXPECT_TRUE(dev.WriteForce({0.5, 0.0, 0.0}));
  fake.run_frames(2);
  double f[3];
  fake.force(fake.force_count() - 1, f);
  EXPECT_NEAR(f[0], 0.5, 1e-12);
  EXPECT_EQ(fake.protocol_errors(), 0);
}

// Reads once a millisecond for up to `seconds`; the number of successful reads, fresh or not.
int ReadFor(OpenHapticsDevice& dev, double seconds, int* stale) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int reads = 0;
  DeviceState s;
  while (std::chrono::steady_clock::now() < until && dev.Read(&s)) {
    ++reads;
    *stale += s.fresh ? 0 : 1;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return reads;
}

TEST(OpenHapticsDeviceTest, SilentlyStalledSchedulerIsDetectedAfterTheGapTimeout) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsParams p = FakeParams();
  p.gap_timeout = 0.05;
  OpenHapticsDevice dev(p);
  ASSERT_TRUE(dev.Open());
  fake.drop(2, 1);
  fake.run_frames(10);  // only 2 frames run: the fake stops calling back
  const auto t0 = std::chrono::steady_clock::now();
  int stale = 0;
  ReadFor(dev, 2.0, &stale);
  const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(dev.error(), DeviceError::kCommError);
  EXPECT_GE(waited, p.gap_timeout);
  EXPECT_LT(waited, 1.0);
}

// A gap of 300 ms in the frames with no error (a loaded machine) is ridden out with the default bound.
TEST(OpenHapticsDeviceTest, AGapWithoutAnErrorIsRiddenOut) {
  FakeHdClient fake;
  fake.set_manual(1);
  OpenHapticsDevice dev(FakeParams());
  ASSERT_GE(OpenHapticsParams{}.gap_timeout, 0.25);
  ASSERT_TRUE(dev.Open());
  fake.run_frames(5);
  int stale = 0;
  const int reads = ReadFor(dev, 0.3, &stale);
  EXPECT_GE(stale, reads - 1);  // the first read sees the last frame; the rest are stale
  EXPECT_EQ(dev.error(), DeviceError::kNone);
  fake.run_frames(1);
  DeviceState s;
  ASSERT_TRUE(dev.Read(&s));
  EXPECT_TRUE(s.fresh);
}

TEST(OpenHapticsDeviceTest, RunsOnTheFakeSchedulerThread) {
  FakeHdClient fake;  // automatic scheduler: its own 1 kHz thread
  OpenHapticsDevice dev(FakeParams());
  ASSERT_TRUE(dev.Open());
  fake.set_hand(1.0, 2.0, 0.0, 0.0);
  DeviceState s;
  for (int i = 0; i < 2000 && dev.frames() < 30; ++i) {
    dev.Read(&s);
    dev.WriteForce({0.1, 0.0, 0.0});
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_GE(dev.frames(), 30u);
  ASSERT_TRUE(dev.Read(&s));
  EXPECT_NEAR(s.p_D.x(), 0.001, kTol);
  dev.Close();
  EXPECT_EQ(fake.protocol_errors(), 0);
  EXPECT_EQ(fake.over_limit_forces(), 0);
}

}  // namespace
}  // namespace kinhaptics::haptics
