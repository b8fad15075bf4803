// Tests mechanisms/linkage.h: the one linkage type answers as the serial arm's and the five-bar's own
// functions do, the mode helpers, and the kind's names.
#include "kinhaptics/mechanisms/linkage.h"

#include <gtest/gtest.h>

#include <cmath>

#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::mechanisms {
namespace {

TEST(LinkageTest, KindNamesRoundTripAndUnknownNamesAreRefused) {
  for (MechanismKind k : kMechanismKinds) {
    EXPECT_EQ(ParseMechanismKind(ToString(k)), k);
    EXPECT_EQ(Kind(DefaultLinkage(k)), k);
    EXPECT_EQ(Name(DefaultLinkage(k)), ToString(k));
  }
  EXPECT_EQ(ToString(MechanismKind::kSerial), "serial");
  EXPECT_EQ(ToString(MechanismKind::kFiveBar), "fivebar");
  EXPECT_FALSE(ParseMechanismKind("five-bar").has_value());
  EXPECT_EQ(Index(MechanismKind::kSerial), 0);
  EXPECT_EQ(Index(MechanismKind::kFiveBar), 1);
}

// Moved from gui's mode_check_test (the GUI's own SameMode is gone): the same two assertions.
TEST(LinkageTest, SameModeComparesOnlyTheMechanismsFields) {
  EXPECT_TRUE(SameMode(MechanismKind::kSerial, Mode{1, {1, 1}, 1}, Mode{1, {-1, 1}, -1}));
  EXPECT_FALSE(SameMode(MechanismKind::kFiveBar, Mode{1, {1, 1}, 1}, Mode{1, {1, 1}, -1}));
  EXPECT_FALSE(SameMode(MechanismKind::kSerial, Mode{1, {1, 1}, 1}, Mode{-1, {1, 1}, 1}));
  EXPECT_TRUE(SameMode(MechanismKind::kFiveBar, Mode{1, {1, -1}, 1}, Mode{-1, {1, -1}, 1}));
}

TEST(LinkageTest, ModeIndexIsThePostureOrTheWorkingModeIndex) {
  EXPECT_EQ(ModeIndex(MechanismKind::kSerial, Mode{1, {-1, -1}, 1}), 0);
  EXPECT_EQ(ModeIndex(MechanismKind::kSerial, Mode{-1, {1, 1}, 1}), 1);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(ModeIndex(MechanismKind::kFiveBar, Mode{-1, kWorkingModes[i], -1}), i);
  EXPECT_EQ(ModeCount(MechanismKind::kSerial), 2);
  EXPECT_EQ(ModeCount(MechanismKind::kFiveBar), 4);
}

TEST(LinkageTest, TrackModeKeepsASignOnASingularityAndTheOtherMechanismsFields) {
  const Mode prev{-1, {-1, 1}, -1};
  // Serial: sin(theta2) > 0 gives posture +1; the five-bar fields stay.
  EXPECT_EQ(TrackMode(MechanismKind::kSerial, {0.3, 1.0, 0, 0}, prev, 1e-9), (Mode{1, {-1, 1}, -1}));
  // Stretched (theta2 = 0): the posture stays.
  EXPECT_EQ(TrackMode(MechanismKind::kSerial, {0.3, 0.0, 0, 0}, prev, 1e-9), prev);
  // Five-bar: t3 - t1 = 1, t4 - t2 = -0.5, t4 - t3 = 0 (a parallel singularity): s1 +1, s2 -1, the assembly
  // mode and the posture stay.
  EXPECT_EQ(TrackMode(MechanismKind::kFiveBar, {0.0, 1.5, 1.0, 1.0}, prev, 1e-9), (Mode{-1, {1, -1}, -1}));
  // t3 - t1 = -1, t4 - t2 = 0 (a leg folded), t4 - t3 = 2.5: s1 -1, s2 stays +1, assembly +1.
  EXPECT_EQ(TrackMode(MechanismKind::kFiveBar, {2.0, 1.5, 1.0, 1.5 + 0.0}, prev, 1e-9).working, (WorkingMode{-1, 1}));
  EXPECT_EQ(TrackMode(MechanismKind::kFiveBar, {0.0, 1.5, -1.0, 1.5}, prev, 1e-9), (Mode{-1, {-1, 1}, 1}));
}

TEST(LinkageTest, KinematicsAgreeWithTheMechanismsOwnFunctions) {
  SerialArm arm;
  arm.limits[1] = {true, -2.0, 2.5};
  const Linkage serial = arm;
  const Eigen::Vector2d p(0.2, 0.1);
  for (int posture : {1, -1}) {
    const auto q = SolveInverse(arm, p, posture);
    ASSERT_TRUE(q.has_value());
    const auto ql = SolveInverse(serial, p, Mode{posture, {1, 1}, 1});
    ASSERT_TRUE(ql.has_value());
    EXPECT_EQ(*ql, Eigen::Vector4d(q->x(), q->y(), 0, 0));
    EXPECT_EQ(EndEffectorPosition(serial, *ql), EndEffectorPosition(arm, *q));
    EXPECT_EQ(ComputeDefiners(serial, *ql).composed, ComputeDefiners(arm, *q).composed);
    EXPECT_EQ(JointLimitIndex(serial, *ql), JointLimitIndex(arm, *q));
    EXPECT_EQ(WithinLimits(serial, *ql), WithinLimits(arm, *q));
    EXPECT_EQ(*Jacobian(serial, *ql), Jacobian(arm, *q));
  }
  const FiveBar fb;
  const Linkage five = fb;
  const Eigen::Vector2d e(0.05, 0.18);
  for (const WorkingMode& wm : kWorkingModes) {
    const auto c = SolveInverse(fb, e, wm);
    ASSERT_TRUE(c.has_value());
    const auto ql = SolveInverse(five, e, Mode{1, wm, -1});
    ASSERT_TRUE(ql.has_value());
    EXPECT_EQ(*ql, Eigen::Vector4d(c->theta1, c->theta2, c->theta3, c->theta4));
    EXPECT_EQ(EndEffectorPosition(five, *ql), EndEffectorPosition(fb, *c));
    EXPECT_EQ(ComputeDefiners(five, *ql).composed, ComputeDefiners(fb, *c).composed);
    // In the mode only with the solution's own assembly mode.
    const int assembly = AssemblyMode(*c);
    EXPECT_TRUE(ReachableInMode(five, e, Mode{1, wm, assembly}));
    EXPECT_FALSE(ReachableInMode(five, e, Mode{1, wm, -assembly}));
  }
  EXPECT_TRUE(ReachableInAnyMode(five, e));
  EXPECT_FALSE(ReachableInAnyMode(serial, {1.0, 0.0}));
}

TEST(LinkageTest, LimitsAndLengthsAreTheActiveMechanisms) {
  Linkage l = FiveBar{};
  Limits(l)[0] = {true, -0.5, 0.5};
  LimitMargin(l) = 0.3;
  EXPECT_TRUE(AsFiveBar(l)->limits[0].enabled);
  EXPECT_EQ(AsFiveBar(l)->limit_margin, 0.3);
  EXPECT_EQ(AsSerial(l), nullptr);
  EXPECT_EQ(LinkCount(l), 4);
  const FiveBar fb;
  EXPECT_EQ(LinkLengths(l), (std::array<double, 4>{fb.l1, fb.l2, fb.l3, fb.l4}));
  EXPECT_EQ(Reach(l), std::max(fb.l1 + fb.l3, fb.l2 + fb.l4));
  l = SerialArm{};
  EXPECT_EQ(LinkCount(l), 2);
  EXPECT_EQ(Reach(l), SerialArm{}.l1 + SerialArm{}.l2);
  EXPECT_FALSE(Limits(l)[0].enabled);
  SerialArm bad;
  bad.l1 = -1;
  const auto e = Validate(Linkage{bad});
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->id, Validate(bad)->id);
  EXPECT_EQ(e->index, Validate(bad)->index);
  EXPECT_EQ(e->what, Validate(bad)->what);
}

TEST(LinkageTest, DefaultBoxAndMapAreTheMechanisms) {
  const SerialArm arm;
  const MapBox a = DefaultBox(Linkage{arm}), b = DefaultBox(arm);
  EXPECT_EQ(a.min_W, b.min_W);
  EXPECT_EQ(a.max_W, b.max_W);
  const FiveBar fb;
  const WorkspaceMap m = ComputeMap(Linkage{fb}, DefaultBox(fb), 32, 32);
  EXPECT_EQ(m.mechanism, MechanismKind::kFiveBar);
  EXPECT_EQ(m.modes.size(), 4u);
  EXPECT_EQ(m.aspects.size(), ComputeMap(fb, DefaultBox(fb), 32, 32).aspects.size());
}

}  // namespace
}  // namespace kinhaptics::mechanisms
