// Tests mouse_device.cpp: the displayed proxy follows the cursor exactly without friction and lags,
// by the control/display law a(r), where the friction is high (pseudo-haptics); buttons and Close.
#include "kinhaptics/haptics/mouse_device.h"

#include <gtest/gtest.h>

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
