// Tests force_envelope.cpp: the envelope from a datasheet, the friction law fitted with room for the coupler,
// and the limiter's peak budget: at most peak_time above the continuous force, a fall of at most fall_rate.
#include "kinhaptics/haptics/force_envelope.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

namespace kinhaptics::haptics {
namespace {

constexpr double kDt = 1e-3;
constexpr double kEps = 1e-12;  // slack on exact per-tick arithmetic

TEST(ForceEnvelopeTest, EnvelopeOfADatasheet) {
  DeviceInfo info;
  info.renders_force = true;
  info.max_peak_force = 7.0;
  info.max_continuous_force = 2.0;
  info.max_stiffness = 900.0;
  const ForceEnvelope e = EnvelopeOf(info, 0.3);
  EXPECT_EQ(e.peak_force, 7.0);
  EXPECT_EQ(e.continuous_force, 2.0);
  EXPECT_EQ(e.stiffness, 900.0);
  EXPECT_EQ(e.peak_time, 0.3);
  EXPECT_FALSE(Validate(e));
}

TEST(ForceEnvelopeTest, TheMouseBorrowsTheTouchEnvelope) {
  DeviceInfo mouse;  // renders no force
  const ForceEnvelope e = EnvelopeOf(mouse);
  EXPECT_EQ(e.continuous_force, TouchEnvelope().continuous_force);
  EXPECT_EQ(e.peak_force, TouchEnvelope().peak_force);
}

TEST(ForceEnvelopeTest, ValidateNamesTheField) {
  ForceEnvelope e = TouchEnvelope();
  e.peak_force = 0.5;
  const auto err = Validate(e);
  ASSERT_TRUE(err);
  EXPECT_NE(err->find("force_envelope.peak_force"), std::string::npos) << *err;
  EXPECT_NE(err->find("0.5"), std::string::npos) << *err;
  e = TouchEnvelope();
  e.continuous_force = std::nan("");
  ASSERT_TRUE(Validate(e));
  EXPECT_NE(Validate(e)->find("continuous_force"), std::string::npos);
}

TEST(ForceEnvelopeTest, FrictionWithinTheContinuousForceIsNotFitted) {
  const FrictionFit fit = FitFrictionLaw(0.6, TouchEnvelope());
  EXPECT_FALSE(fit.fitted);
  EXPECT_EQ(fit.c_rendered, 0.6);
  EXPECT_EQ(fit.scale(), 1.0);
  EXPECT_NE(Describe(fit).find("as set"), std::string::npos) << Describe(fit);
}

TEST(ForceEnvelopeTest, FrictionAboveTheContinuousForceIsScaledWithRoomForTheCoupler) {
  const ForceEnvelope e = TouchEnvelope();
  const FrictionFit fit = FitFrictionLaw(2.0 * e.continuous_force, e);
  EXPECT_TRUE(fit.fitted);
  EXPECT_NEAR(fit.c_rendered, (1.0 - kCouplerReserve) * e.continuous_force, kEps);
  EXPECT_LT(fit.c_rendered, e.continuous_force);
  EXPECT_NEAR(fit.scale(), fit.c_rendered / fit.c_scene, kEps);
  EXPECT_NE(Describe(fit).find("fitted"), std::string::npos) << Describe(fit);
  // Forces scaled up at the device leave less room in scene newtons.
  EXPECT_NEAR(FitFrictionLaw(10.0, e, 2.0).c_rendered, fit.c_rendered / 2.0, kEps);
}

// A command that stays above the continuous force (a hand pushing on a stop).
TEST(ForceEnvelopeTest, PeakBudgetEndsInARampNeverAStep) {
  const ForceEnvelope e = TouchEnvelope();
  EnvelopeLimiter lim(e, kDt);
  const double command = 2.41;
  double prev_sent = 0, above_time = 0;
  for (int i = 0; i < 2000; ++i) {
    const double sent = std::min(command, lim.limit());
    if (i > 0) {
      EXPECT_GE(sent, prev_sent - e.fall_rate * kDt - kEps) << "tick " << i;
    }
    if (sent > e.continuous_force) above_time += kDt;
    lim.Update(sent, command);
    prev_sent = sent;
  }
  EXPECT_LE(above_time, e.peak_time + kEps);
  EXPECT_GT(above_time, 0.5 * e.peak_time);  // the budget was used, not skipped
  EXPECT_NEAR(lim.limit(), e.continuous_force, kEps);
}

TEST(ForceEnvelopeTest, BudgetRefillsWhileTheCommandIsWithinTheContinuousForce) {
  const ForceEnvelope e = TouchEnvelope();
  EnvelopeLimiter lim(e, kDt);
  for (int i = 0; i < 500; ++i) lim.Update(std::min(2.0, lim.limit()), 2.0);
  EXPECT_TRUE(lim.exhausted());
  EXPECT_NEAR(lim.limit(), e.continuous_force, kEps);
  for (int i = 0; i < 400 && lim.exhausted(); ++i) lim.Update(0.5, 0.5);
  EXPECT_FALSE(lim.exhausted());
  EXPECT_EQ(lim.limit(), e.peak_force);
}

}  // namespace
}  // namespace kinhaptics::haptics
