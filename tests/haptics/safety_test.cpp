// Tests safety.cpp: zero when not held, engage waits for a small command then ramps at a bounded rate,
// saturation at the peak and, after peak_time, at the continuous force, non-finite -> zero + counter.
#include "kinhaptics/haptics/safety.h"

#include <gtest/gtest.h>

#include <limits>

namespace kinhaptics::haptics {
namespace {

constexpr double kDt = 1e-3;
constexpr double kEps = 1e-12;  // slack on exact slew-limit arithmetic

ForceSafety MakeSafety() { return ForceSafety(SafetyParams{}, kDt, 3.3, 0.88); }

TEST(SafetyTest, ZeroWhenNothingIsHeld) {
  ForceSafety s = MakeSafety();
  const Eigen::Vector3d f = s.Apply({0.5, 0, 0}, false);
  EXPECT_EQ(f.norm(), 0.0);
  EXPECT_EQ(s.state(), EngageState::kReleased);
}

TEST(SafetyTest, WaitsWhileTheCommandIsLarge) {
  ForceSafety s = MakeSafety();
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(s.Apply({2.0, 0, 0}, true).norm(), 0.0);
    EXPECT_EQ(s.state(), EngageState::kWaiting);
  }
}

TEST(SafetyTest, RampIsBoundedByTheRampRate) {
  ForceSafety s = MakeSafety();
  s.Apply({0.1, 0, 0}, true);  // small: engage
  EXPECT_NE(s.state(), EngageState::kWaiting);
  Eigen::Vector3d prev = s.last_output();
  const double max_step = SafetyParams{}.ramp_rate * kDt;
  int ramp_ticks = 0;
  for (int i = 0; i < 150; ++i) {  // the ramp, then the peak before its budget ends (the fall starts early)
    const Eigen::Vector3d f = s.Apply({0.0, 3.0, 0}, true);  // a sudden 3 N command
    EXPECT_LE((f - prev).norm(), max_step + kEps);
    if (s.state() == EngageState::kRamping) ++ramp_ticks;
    prev = f;
  }
  EXPECT_GE(ramp_ticks, static_cast<int>(SafetyParams{}.ramp_time / kDt) - 2);  // -2: float sum of dt
  EXPECT_EQ(s.state(), EngageState::kEngaged);
  EXPECT_NEAR(prev.y(), 3.0, kEps);  // still within the peak budget
}

TEST(SafetyTest, NeverAbovePeakAndContinuousAfterPeakTime) {
  ForceSafety s = MakeSafety();
  s.Apply({0, 0, 0}, true);
  const int peak_ticks = static_cast<int>(SafetyParams{}.peak_time / kDt);
  for (int i = 0; i < 3 * peak_ticks; ++i) {
    const Eigen::Vector3d f = s.Apply({10.0, 0, 0}, true);
    EXPECT_LE(f.norm(), 3.3 + kEps);
    if (i >= peak_ticks + 2) {  // (+2: the float sum of dt) and it stays there
      EXPECT_LE(f.norm(), 0.88 + kEps) << i;
    }
  }
  EXPECT_GT(s.saturated_count(), 0u);
}

TEST(SafetyTest, PeakBudgetRefillsBelowTheContinuousForce) {
  ForceSafety s = MakeSafety();
  s.Apply({0, 0, 0}, true);
  for (int i = 0; i < 400; ++i) s.Apply({3.0, 0, 0}, true);
  EXPECT_LE(s.last_output().norm(), 0.88 + kEps);
  for (int i = 0; i < 400; ++i) s.Apply({0.1, 0, 0}, true);
  EXPECT_EQ(s.over_continuous_time(), 0.0);
  EXPECT_NEAR(s.Apply({3.0, 0, 0}, true).norm(), 3.0, kEps);  // the peak is available again
}

TEST(SafetyTest, NonFiniteGivesZeroAndCounts) {
  ForceSafety s = MakeSafety();
  s.Apply({0, 0, 0}, true);
  s.Apply({0.2, 0, 0}, true);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d f = s.Apply({nan, 0, 0}, true);
  EXPECT_TRUE(f.allFinite());
  EXPECT_EQ(f.norm(), 0.0);
  EXPECT_EQ(s.nonfinite_count(), 1u);
  s.Apply({std::numeric_limits<double>::infinity(), 0, 0}, true);
  EXPECT_EQ(s.nonfinite_count(), 2u);
}

TEST(SafetyTest, PlaneForceDoesNotHoldBackTheEngageButRampsIn) {
  ForceSafety s = MakeSafety();
  const Eigen::Vector3d off_plane(0.1, 0.0, -2.0);  // caught 3 mm off the plane
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d f = s.Apply(off_plane, true);
    EXPECT_LE((f - prev).norm(), SafetyParams{}.ramp_rate * kDt + kEps);
    prev = f;
  }
  EXPECT_EQ(s.state(), EngageState::kRamping);
  EXPECT_NEAR(prev.z(), -2.0, kEps);
}

TEST(SafetyTest, ResetMakesTheNextCatchRampAgain) {
  ForceSafety s = MakeSafety();
  s.Apply({0, 0, 0}, true);
  for (int i = 0; i < 200; ++i) s.Apply({0.5, 0, 0}, true);
  EXPECT_EQ(s.state(), EngageState::kEngaged);
  s.Reset();
  EXPECT_EQ(s.Apply({2.0, 0, 0}, true).norm(), 0.0);
  EXPECT_EQ(s.state(), EngageState::kWaiting);
}

TEST(SafetyTest, ZeroLimitsSendNothing) {
  ForceSafety s(SafetyParams{}, kDt, 0.0, 0.0);
  s.Apply({0, 0, 0}, true);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(s.Apply({0.1, 0.1, 0}, true).norm(), 0.0);
}

}  // namespace
}  // namespace kinhaptics::haptics
