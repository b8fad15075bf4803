// Tests mouse_device.cpp: the displayed proxy follows the cursor exactly without friction and lags,
// by the control/display law a(r), where the friction is high (pseudo-haptics); buttons and Close.
#include "kinhaptics/haptics/mouse_device.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace kinhaptics::haptics {
namespace {

constexpr double kTol = 1e-12;  // exact arithmetic of one update

TEST(MouseDeviceTest, FollowsTheCursorExactlyWithoutFriction) {
  MouseDevice mouse;
  DeviceState s;
  mouse.SetCursor({0.1, 0.2}, true);
  ASSERT_TRUE(mouse.Read(&s));
  mouse.SetFrictionRatio(0.0);
  for (int i = 1; i <= 100; ++i) {
    const Eigen::Vector2d c(0.1 + 1e-4 * i, 0.2);
    mouse.SetCursor(c, true);
    ASSERT_TRUE(mouse.Read(&s));
    EXPECT_NEAR(s.p_D.x(), c.x(), kTol);
    EXPECT_NEAR(s.p_D.y(), c.y(), kTol);
  }
  EXPECT_NEAR(s.v_D.x(), 0.1, 1e-9);  // 1e-4 m per 1 ms tick
  EXPECT_EQ(s.buttons, 1u);
}

TEST(MouseDeviceTest, LagsWhereFrictionIsHigh) {
  MouseParams params;
  MouseDevice mouse(params);
  DeviceState s;
  mouse.SetCursor({0.0, 0.0}, true);
  mouse.Read(&s);
  mouse.SetFrictionRatio(1.0);
  mouse.SetCursor({0.01, 0.0}, true);  // a 10 mm jump of the cursor
  mouse.Read(&s);
  const double a_min = 1.0 - std::exp(-params.dt / params.slow_time_constant);
  EXPECT_NEAR(s.p_D.x(), 0.01 * a_min, kTol);
  // After one time constant it has covered about 1 - 1/e of the way.
  const int ticks = static_cast<int>(params.slow_time_constant / params.dt);
  for (int i = 1; i < ticks; ++i) mouse.Read(&s);
  EXPECT_NEAR(s.p_D.x(), 0.01 * (1.0 - std::exp(-1.0)), 1e-5);
}

TEST(MouseDeviceTest, HalfFrictionLagsLessThanFullFriction) {
  auto covered_after = [](double r, int ticks) {
    MouseDevice mouse;
    DeviceState s;
    mouse.SetCursor({0.0, 0.0}, true);
    mouse.Read(&s);
    mouse.SetFrictionRatio(r);
    mouse.SetCursor({0.01, 0.0}, true);
    for (int i = 0; i < ticks; ++i) mouse.Read(&s);
    return s.p_D.x();
  };
  EXPECT_LT(covered_after(1.0, 20), covered_after(0.5, 20));
  EXPECT_LT(covered_after(0.5, 20), covered_after(0.0, 20));
}

TEST(MouseDeviceTest, ClosedMouseReadsNothing) {
  MouseDevice mouse;
  DeviceState s;
  mouse.Close();
  EXPECT_FALSE(mouse.Read(&s));
  EXPECT_EQ(mouse.error(), DeviceError::kNotOpen);
  EXPECT_TRUE(mouse.Open());
  EXPECT_TRUE(mouse.Read(&s));
  EXPECT_FALSE(mouse.info().renders_force);
}

}  // namespace
}  // namespace kinhaptics::haptics

namespace kinhaptics::haptics {
namespace {

// The pointer's path: knots on the device's clock, interpolated tick by tick between them (no friction, so
// the proxy is the path itself).
TEST(MouseDeviceTest, KnotsAheadOfTheClockAreInterpolatedTickByTick) {
  MouseDevice mouse;
  DeviceState s;
  mouse.SetFrictionRatio(0.0);
  ASSERT_TRUE(mouse.PushKnot({0.0, {0.0, 0.0}, true, false}));
  ASSERT_TRUE(mouse.PushKnot({0.1, {0.01, 0.02}, true, true}));  // 100 ms ahead: a glide
  for (int i = 0; i <= 100; ++i) {
    EXPECT_NEAR(mouse.Now(), i * 1e-3, 1e-12);
    ASSERT_TRUE(mouse.Read(&s));
    EXPECT_NEAR(s.p_D.x(), 0.01 * i / 100.0, 1e-12) << i;
    EXPECT_NEAR(s.p_D.y(), 0.02 * i / 100.0, 1e-12) << i;
    EXPECT_EQ(s.buttons, 1u);
  }
  mouse.Read(&s);  // past the last knot: held there
  EXPECT_NEAR(s.p_D.x(), 0.01, 1e-12);
  EXPECT_EQ(mouse.late_knots(), 0u);
}

TEST(MouseDeviceTest, AJumpKnotHoldsThePointUntilItsTimeAndTheButtonFollowsTheKnots) {
  MouseDevice mouse;
  DeviceState s;
  mouse.SetFrictionRatio(0.0);
  mouse.PushKnot({0.0, {0.0, 0.0}, false, false});
  mouse.PushKnot({0.005, {0.03, 0.0}, true, false});  // a jump, pressed, at 5 ms
  for (int i = 0; i < 5; ++i) {
    mouse.Read(&s);
    EXPECT_EQ(s.p_D.x(), 0.0) << i;
    EXPECT_EQ(s.buttons, 0u) << i;
  }
  mouse.Read(&s);
  EXPECT_DOUBLE_EQ(s.p_D.x(), 0.03);
  EXPECT_EQ(s.buttons, 1u);
}

// The live pointer: each frame's point is a knot the live delay ahead, so that the path glides from one
// frame's point to the next instead of jumping at each frame.
TEST(MouseDeviceTest, LivePointerGlidesBetweenFramesWithItsDelay) {
  MouseDevice mouse;
  DeviceState s;
  mouse.SetFrictionRatio(0.0);
  mouse.SetLiveDelay(0.15);
  mouse.SetCursor({0.0, 0.0}, false);  // knot at 0.15 s
  for (int i = 0; i < 125; ++i) mouse.Read(&s);
  mouse.SetCursor({0.0125, 0.0}, false);  // a frame 125 ms later: knot at 0.275 s
  double max_step = 0, last = s.p_D.x();
  for (int i = 0; i < 200; ++i) {
    mouse.Read(&s);
    max_step = std::max(max_step, std::abs(s.p_D.x() - last));
    last = s.p_D.x();
  }
  EXPECT_NEAR(s.p_D.x(), 0.0125, 1e-12);
  EXPECT_NEAR(max_step, 0.0125 / 125, 1e-9);  // 0.1 mm a tick, not a 12.5 mm jump
}

TEST(MouseDeviceTest, LateAndBackwardKnotsAreTakenAtOnceAndCounted) {
  MouseDevice mouse;
  DeviceState s;
  mouse.SetFrictionRatio(0.0);
  for (int i = 0; i < 50; ++i) mouse.Read(&s);
  mouse.PushKnot({0.01, {0.02, 0.0}, false, true});  // 40 ms after its time
  mouse.Read(&s);
  EXPECT_DOUBLE_EQ(s.p_D.x(), 0.02);
  EXPECT_EQ(mouse.late_knots(), 1u);
  mouse.PushKnot({0.2, {0.04, 0.0}, false, true});
  mouse.PushKnot({0.1, {0.05, 0.0}, false, true});  // before the one sent: moved to 0.2 s
  for (int i = 0; i < 200; ++i) mouse.Read(&s);
  EXPECT_DOUBLE_EQ(s.p_D.x(), 0.05);
}

}  // namespace
}  // namespace kinhaptics::haptics
