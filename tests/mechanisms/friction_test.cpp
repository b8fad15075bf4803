// Tests mechanisms/friction.h: the friction law F(d) at and between its breakpoints, validation, definers.
#include "kinhaptics/mechanisms/friction.h"

#include <gtest/gtest.h>

#include <limits>

namespace kinhaptics::mechanisms {
namespace {

TEST(FrictionTest, MagnitudeFollowsThePiecewiseLaw) {
  const FrictionLaw law{2.0, 0.6, 0.2};
  EXPECT_DOUBLE_EQ(FrictionMagnitude(law, 1.0), 0.0);
  EXPECT_DOUBLE_EQ(FrictionMagnitude(law, 0.61), 0.0);
  EXPECT_DOUBLE_EQ(FrictionMagnitude(law, 0.6), 0.0);  // c (f1 - f1) / (f1 - f2)
  EXPECT_NEAR(FrictionMagnitude(law, 0.4), 1.0, 1e-12);
  EXPECT_NEAR(FrictionMagnitude(law, 0.3), 1.5, 1e-12);
  EXPECT_DOUBLE_EQ(FrictionMagnitude(law, 0.2), 2.0);
  EXPECT_DOUBLE_EQ(FrictionMagnitude(law, 0.0), 2.0);
}

TEST(FrictionTest, MagnitudeIsContinuousAndNonIncreasingInD) {
  const FrictionLaw law{1.5, 0.5, 0.1};
  double prev = FrictionMagnitude(law, 0.0);
  for (int i = 1; i <= 1000; ++i) {
    const double f = FrictionMagnitude(law, i / 1000.0);
    EXPECT_LE(f, prev + 1e-15);
    EXPECT_LT(prev - f, 0.02);  // slope c / (f1 - f2) = 3.75 N per unit d, step 1e-3
    prev = f;
  }
}

TEST(FrictionTest, OutOfRangeAndNonFiniteDefinersAreBounded) {
  const FrictionLaw law{1.0, 0.5, 0.1};
  EXPECT_DOUBLE_EQ(FrictionMagnitude(law, -3.0), 1.0);
  EXPECT_DOUBLE_EQ(FrictionMagnitude(law, 7.0), 0.0);
  EXPECT_DOUBLE_EQ(FrictionMagnitude(law, std::numeric_limits<double>::quiet_NaN()), 1.0);
}

TEST(FrictionTest, ValidateRejectsEachInvalidFactor) {
  EXPECT_FALSE(Validate(FrictionLaw{1.0, 0.5, 0.1}).has_value());
  EXPECT_FALSE(Validate(FrictionLaw{0.0, 1.0, 0.0}).has_value());
  ASSERT_TRUE(Validate(FrictionLaw{-1.0, 0.5, 0.1}).has_value());
  EXPECT_EQ(Validate(FrictionLaw{-1.0, 0.5, 0.1})->id, ParamId::kFrictionC);
  EXPECT_EQ(Validate(FrictionLaw{1.0, 0.3, 0.5})->id, ParamId::kFrictionF2);
  EXPECT_TRUE(Validate(FrictionLaw{1.0, 0.3, 0.3}).has_value());   // f2 == f1
  EXPECT_TRUE(Validate(FrictionLaw{1.0, 0.3, 0.5}).has_value());   // f2 > f1
  EXPECT_TRUE(Validate(FrictionLaw{1.0, 1.2, 0.1}).has_value());   // f1 > 1
  EXPECT_TRUE(Validate(FrictionLaw{1.0, 0.5, -0.1}).has_value());  // f2 < 0
  EXPECT_THROW(ValidateOrThrow(FrictionLaw{1.0, 0.3, 0.5}), std::invalid_argument);
}

TEST(FrictionTest, RenderingModesParseAndPrint) {
  for (auto m : {RenderingMode::kInside, RenderingMode::kOutside, RenderingMode::kComposed}) {
    EXPECT_EQ(ParseRenderingMode(ToString(m)), m);
  }
  EXPECT_FALSE(ParseRenderingMode("sideways").has_value());
}

TEST(FrictionTest, SerialDefinersAreIndexJAndTheLimitDefinerAndTheirProduct) {
  SerialArm arm;
  arm.limits[0] = {true, -1.0, 1.0};
  arm.limit_margin = 0.2;
  const Definers d = ComputeDefiners(arm, {0.9, kPi / 6});
  EXPECT_NEAR(d.inside, 0.5, 1e-12);
  EXPECT_NEAR(d.outside, 0.5, 1e-12);
  EXPECT_NEAR(d.composed, 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(d.Get(RenderingMode::kInside), d.inside);
  EXPECT_DOUBLE_EQ(d.Get(RenderingMode::kOutside), d.outside);
  EXPECT_DOUBLE_EQ(d.Get(RenderingMode::kComposed), d.composed);
}

TEST(FrictionTest, FiveBarDefinersAreIndexAAndIndexBTimesTheLimitDefiner) {
  FiveBar fb;
  const FiveBarConfig c{0.3, 2.0, 1.3, 2.4};
  const Definers d = ComputeDefiners(fb, c);
  EXPECT_NEAR(d.inside, std::abs(std::sin(2.4 - 1.3)), 1e-15);
  EXPECT_NEAR(d.outside, std::abs(std::sin(1.3 - 0.3) * std::sin(2.4 - 2.0)), 1e-15);
  EXPECT_NEAR(d.composed, d.inside * d.outside, 1e-15);
  fb.limits[0] = {true, 0.0, 0.35};
  fb.limit_margin = 0.1;
  const Definers lim = ComputeDefiners(fb, c);
  EXPECT_NEAR(lim.outside, d.outside * 0.5, 1e-12);  // theta1 is 0.05 from the stop: limit index 0.5
}

}  // namespace
}  // namespace kinhaptics::mechanisms
