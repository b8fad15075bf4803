// Tests safety.cpp: zero when not held, engage waits for a small command then ramps at a bounded rate,
// saturation at the peak and, after peak_time, at the continuous force, non-finite -> zero + counter.
#include "kinhaptics/haptics/safety.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>
#include <vector>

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
  // The force held before fades out at the fall rate (0.5 N: 5 ticks), then nothing until a small command.
  const double fall = ForceEnvelope{}.fall_rate * kDt;
  double prev = 0.5;
  for (int i = 0; i < 10; ++i) {
    const double n = s.Apply({2.0, 0, 0}, true).norm();
    EXPECT_NEAR(n, std::max(0.0, prev - fall), kEps) << i;
    EXPECT_EQ(s.state(), EngageState::kWaiting);
    prev = n;
  }
  EXPECT_EQ(prev, 0.0);
}

// Step 5: whatever makes the force fall (a release, a sudden drop of the command, a reversal, a turn),
// what is sent falls along its previous direction by at most fall_rate dt a tick, on the way from the old
// force to the new one; the part added is reported as the fade. Safety first: a non-finite command and a
// new device still give zero at once.
TEST(SafetyTest, TheForceSentNeverFallsFasterThanTheFallRate) {
  const double fall = ForceEnvelope{}.fall_rate * kDt;
  const auto engaged_at = [](ForceSafety& s, const Eigen::Vector3d& f) {
    s.Apply({0, 0, 0}, true);
    for (int i = 0; i < 300; ++i) s.Apply(f, true);
    EXPECT_EQ(s.state(), EngageState::kEngaged);
    EXPECT_NEAR((s.last_output() - f).norm(), 0.0, kEps);
  };
  struct Case {
    const char* what;
    Eigen::Vector3d next;
    bool held;
  };
  for (const Case& c : {Case{"release", {0.8, 0, 0}, false}, Case{"drop", {0.1, 0, 0}, true},
                        Case{"reversal", {-0.6, 0.1, 0}, true}, Case{"sideways", {0, 0.05, 0}, true}}) {
    ForceSafety s = MakeSafety();
    const Eigen::Vector3d start(0.8, 0.0, 0.1);
    engaged_at(s, start);
    Eigen::Vector3d prev = s.last_output();
    int faded = 0;
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector3d f = s.Apply(c.next, c.held);
      const Eigen::Vector3d u = prev.norm() > 0.0 ? Eigen::Vector3d(prev.normalized()) : Eigen::Vector3d::Zero();
      EXPECT_GE(f.dot(u), prev.norm() - fall - kEps) << c.what << " tick " << i;
      EXPECT_LE(f.norm(), 3.3 + kEps);
      if (s.last_fade().norm() > 0.0) {
        ++faded;
        EXPECT_NEAR(f.dot(u), prev.norm() - fall, 1e-9) << c.what << " tick " << i;  // no slower than needed
      }
      prev = f;
    }
    EXPECT_GT(faded, 0) << c.what;
    EXPECT_NEAR((prev - (c.held ? c.next : Eigen::Vector3d::Zero())).norm(), 0.0, kEps) << c.what;  // arrived
    EXPECT_EQ(s.last_fade().norm(), 0.0) << c.what;
  }
  {
    ForceSafety s = MakeSafety();
    engaged_at(s, {0.8, 0, 0});
    EXPECT_EQ(s.Apply({std::numeric_limits<double>::quiet_NaN(), 0, 0}, true).norm(), 0.0);
  }
  {
    ForceSafety s = MakeSafety();
    engaged_at(s, {0.8, 0, 0});
    s.SetEnvelope(TouchEnvelope());  // another device
    EXPECT_EQ(s.last_output().norm(), 0.0);
    EXPECT_EQ(s.Apply({0.8, 0, 0}, true).norm(), 0.0);
  }
}

// A reversal ramps through zero: from +0.8 N to -0.8 N along x the force sent goes down 0.1 N a tick
// through zero (never turning round in one tick), then takes the new force at once (a rise is not held).
TEST(SafetyTest, AReversalRampsThroughZeroAndTheRiseAfterItIsStiff) {
  const double fall = ForceEnvelope{}.fall_rate * kDt;
  ForceSafety s = MakeSafety();
  s.Apply({0, 0, 0}, true);
  for (int i = 0; i < 300; ++i) s.Apply({0.8, 0, 0}, true);
  ASSERT_EQ(s.state(), EngageState::kEngaged);
  std::vector<double> x;
  Eigen::Vector3d prev = s.last_output();
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d f = s.Apply({-0.8, 0, 0}, true);
    EXPECT_GE(f.dot(prev.normalized()), prev.norm() - fall - kEps) << i;
    x.push_back(f.x());
    prev = f;
  }
  // 0.7, 0.6, ..., 0.0 (8 ticks), then -0.1 (the fall rule from a zero-ish force), then -0.8 at once.
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(x[i], 0.8 - fall * (i + 1), 1e-9) << i;
  EXPECT_NEAR(x.back(), -0.8, kEps);
  int ticks_to_arrive = 0;
  while (ticks_to_arrive < 20 && std::abs(x[ticks_to_arrive] + 0.8) > kEps) ++ticks_to_arrive;
  EXPECT_LE(ticks_to_arrive, 10);  // |f_prev| / (fall_rate dt) + 1 ticks: the documented bound
}

// After a gap or a force pause the force goes on from what was last sent: up at the ramp rate, down at the
// fall rate.
TEST(SafetyTest, RerampStartsFromTheLastForce) {
  ForceSafety s = MakeSafety();
  s.Apply({0, 0, 0}, true);
  for (int i = 0; i < 300; ++i) s.Apply({0.6, 0, 0}, true);
  s.Reramp();
  EXPECT_NEAR(s.Apply({0.0, 0, 0}, true).norm(), 0.5, kEps);
  s.Reramp();
  EXPECT_NEAR(s.Apply({3.0, 0, 0}, true).norm(), 0.5 + SafetyParams{}.ramp_rate * kDt, kEps);
  EXPECT_EQ(s.state(), EngageState::kRamping);
}

TEST(SafetyTest, ZeroLimitsSendNothing) {
  ForceSafety s(SafetyParams{}, kDt, 0.0, 0.0);
  s.Apply({0, 0, 0}, true);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(s.Apply({0.1, 0.1, 0}, true).norm(), 0.0);
}

}  // namespace
}  // namespace kinhaptics::haptics
