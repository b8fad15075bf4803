// Tests mechanisms/joint_limits.h: unwrapping into a range, the joint-limit index of paper Fig. 3, validation.
#include "kinhaptics/mechanisms/joint_limits.h"

#include <gtest/gtest.h>

namespace kinhaptics::mechanisms {
namespace {

TEST(JointLimitsTest, DisabledLimitHasZeroIndexAndAlwaysHolds) {
  const JointLimit off;
  EXPECT_DOUBLE_EQ(JointLimitIndex(123.0, off, 0.1), 0.0);
  EXPECT_TRUE(WithinLimit(-50.0, off));
  EXPECT_DOUBLE_EQ(UnwrapIntoRange(7.0, off), 7.0);
}

TEST(JointLimitsTest, IndexIsZeroAwayOneAtTheStopAndLinearBetween) {
  const JointLimit lim{true, -0.5, 1.5};
  const double w = 0.25;
  EXPECT_DOUBLE_EQ(JointLimitIndex(0.5, lim, w), 0.0);
  EXPECT_DOUBLE_EQ(JointLimitIndex(1.25, lim, w), 0.0);
  EXPECT_NEAR(JointLimitIndex(1.3, lim, w), 0.2, 1e-12);
  EXPECT_NEAR(JointLimitIndex(-0.4, lim, w), 0.6, 1e-12);
  EXPECT_DOUBLE_EQ(JointLimitIndex(1.5, lim, w), 1.0);
  EXPECT_DOUBLE_EQ(JointLimitIndex(-0.5, lim, w), 1.0);
  EXPECT_DOUBLE_EQ(JointLimitIndex(2.0, lim, w), 1.0);  // beyond the stop
}

TEST(JointLimitsTest, AnglesAreUnwrappedIntoTheRangeBeforeTheCheck) {
  const JointLimit lim{true, 2.5, 3.8};  // straddles pi
  EXPECT_TRUE(WithinLimit(-3.0, lim));   // -3.0 + 2 pi = 3.28
  EXPECT_NEAR(UnwrapIntoRange(-3.0, lim), -3.0 + 2 * kPi, 1e-15);
  EXPECT_FALSE(WithinLimit(0.0, lim));
}

TEST(JointLimitsTest, ValidateSaysTheRuleAndTheValues) {
  EXPECT_FALSE(ValidateJointLimit({true, -1, 1}).has_value());
  const auto e = ValidateJointLimit({true, 1, -1});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(*e, "needs min < max, got min 1 and max -1");
  EXPECT_TRUE(ValidateJointLimit({true, 0, 7}).has_value());
  EXPECT_TRUE(ValidateJointLimit({true, 0, std::numeric_limits<double>::infinity()}).has_value());
}

}  // namespace
}  // namespace kinhaptics::mechanisms
