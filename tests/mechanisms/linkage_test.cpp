// Tests mechanisms/linkage.h: the one linkage type answers as the serial arm's and the five-bar's own
// functions do, the mode helpers, and the kind's names.
#include "kinhaptics/mechanisms/linkage.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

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

TEST(LinkageTest, EachKindHasOneDisplayNameOneShortNameAndItsLengthsModesAndLinks) {
  EXPECT_EQ(DisplayName(MechanismKind::kSerial), "Serial RR arm");
  EXPECT_EQ(DisplayName(MechanismKind::kFiveBar), "Five-bar");
  EXPECT_EQ(ShortName(MechanismKind::kSerial), "serial arm");
  EXPECT_EQ(ShortName(MechanismKind::kFiveBar), "five-bar");
  ASSERT_EQ(LengthNames(MechanismKind::kSerial).size(), 2u);
  EXPECT_EQ(LengthNames(MechanismKind::kSerial)[1], "l2");
  ASSERT_EQ(LengthNames(MechanismKind::kFiveBar).size(), 5u);
  EXPECT_EQ(LengthNames(MechanismKind::kFiveBar)[0], "l0");
  SerialArm arm;
  arm.l1 = 0.21;
  arm.l2 = 0.14;
  FiveBar fb;
  fb.l0 = 0.09;
  fb.l4 = 0.17;
  const Linkage serial = arm, five = fb;
  EXPECT_EQ(std::vector<double>(GeometryLengths(serial).begin(), GeometryLengths(serial).end()),
            (std::vector<double>{0.21, 0.14}));
  EXPECT_EQ(std::vector<double>(GeometryLengths(five).begin(), GeometryLengths(five).end()),
            (std::vector<double>{0.09, fb.l1, fb.l2, fb.l3, 0.17}));
  EXPECT_EQ(LinkCount(MechanismKind::kSerial), 2);
  EXPECT_EQ(LinkCount(MechanismKind::kFiveBar), 4);
  EXPECT_EQ(ModeCount(serial), 2);
  EXPECT_EQ(ModeCount(five), 4);
  EXPECT_EQ(LegCount(serial), 1);
  EXPECT_EQ(LegCount(five), 2);
}

TEST(LinkageTest, ModeTextNamesTheMechanismsOwnFields) {
  EXPECT_EQ(ModeText(MechanismKind::kSerial, Mode{-1, {1, -1}, 1}), "posture -1");
  EXPECT_EQ(ModeText(MechanismKind::kSerial, Mode{1, {-1, -1}, -1}), "posture +1");
  EXPECT_EQ(ModeText(MechanismKind::kFiveBar, Mode{-1, {1, -1}, -1}), "working mode (+,-), assembly -1");
  EXPECT_EQ(ModeText(MechanismKind::kFiveBar, Mode{1, {-1, 1}, 0}), "working mode (-,+), assembly 0");
  EXPECT_EQ(ModeIndexText(MechanismKind::kSerial, 1), "posture -1");
  EXPECT_EQ(ModeIndexText(MechanismKind::kSerial, 1, "\u2212"), "posture \u22121");
  EXPECT_EQ(ModeIndexText(MechanismKind::kFiveBar, 2), "working mode (-,+)");
  EXPECT_EQ(ModeIndexText(MechanismKind::kFiveBar, -1), "best of the 4 working modes");
  EXPECT_EQ(ModeIndexText(MechanismKind::kSerial, -1), "best of both postures");
  for (MechanismKind k : kMechanismKinds) {
    for (int i = 0; i < ModeCount(k); ++i) EXPECT_EQ(ModeIndex(k, ModeOfIndex(k, i)), i);
  }
  EXPECT_EQ(ModeOfIndex(MechanismKind::kSerial, 1), (Mode{-1, {1, 1}, 1}));
  EXPECT_EQ(ModeOfIndex(MechanismKind::kFiveBar, 3), (Mode{1, {-1, -1}, 1}));
}

TEST(LinkageTest, LinkagesAreEqualWhenEveryFieldIs) {
  Linkage a = FiveBar{}, b = FiveBar{};
  EXPECT_TRUE(a == b);
  AsFiveBar(b)->limits[1].max = 1.0;
  EXPECT_FALSE(a == b);
  AsFiveBar(b)->limits[1].max = AsFiveBar(a)->limits[1].max;
  AsFiveBar(b)->limit_margin = 0.2;
  EXPECT_FALSE(a == b);
  EXPECT_FALSE(a == Linkage{SerialArm{}});
  EXPECT_TRUE(Linkage{SerialArm{}} == Linkage{SerialArm{}});
}

TEST(LinkageTest, JointPointsAndLinksAreTheMechanismsJoints) {
  const SerialArm arm;
  const Eigen::Vector4d qs(0.4, -1.1, 0, 0);
  const LinkagePoints ps = JointPoints(Linkage{arm}, qs);
  EXPECT_EQ(ps.legs, 1);
  EXPECT_EQ(ps.base[0], Eigen::Vector2d::Zero());
  EXPECT_EQ(ps.elbow[0], ElbowPosition(arm, qs.head<2>()));
  EXPECT_EQ(ps.e, EndEffectorPosition(arm, qs.head<2>()));
  const LinkSegments ls = Links(Linkage{arm}, qs);
  ASSERT_EQ(ls.count, 2);
  EXPECT_EQ(ls.s[0].b, ls.s[1].a);
  EXPECT_NEAR((ls.s[0].b - ls.s[0].a).norm(), arm.l1, 1e-15);
  EXPECT_NEAR((ls.s[1].b - ls.s[1].a).norm(), arm.l2, 1e-15);
  const FiveBar fb;
  const auto c = SolveInverse(fb, {0.05, 0.18}, WorkingMode{1, -1});
  ASSERT_TRUE(c.has_value());
  const Eigen::Vector4d qf(c->theta1, c->theta2, c->theta3, c->theta4);
  const LinkSegments lf = Links(Linkage{fb}, qf);
  ASSERT_EQ(lf.count, 4);
  EXPECT_EQ(lf.s[1].a, Eigen::Vector2d(fb.l0, 0));
  EXPECT_EQ(lf.s[0].b, ElbowB1(fb, c->theta1));
  EXPECT_EQ(lf.s[1].b, ElbowB2(fb, c->theta2));
  EXPECT_EQ(lf.s[2].b, EndEffectorPosition(fb, *c));
  const double lengths[] = {fb.l1, fb.l2, fb.l3, fb.l4};
  for (int i = 0; i < 4; ++i) EXPECT_NEAR((lf.s[i].b - lf.s[i].a).norm(), lengths[i], 1e-12) << i;
  // Leg 2 closes the chain at E: the loop gap is zero there and the length of a shift of E elsewhere.
  EXPECT_NEAR((lf.s[3].b - lf.s[2].b).norm(), 0.0, 1e-12);
  EXPECT_NEAR(LoopGap(Linkage{fb}, qf, lf.s[2].b), 0.0, 1e-12);
  EXPECT_NEAR(LoopGap(Linkage{fb}, qf, lf.s[2].b + Eigen::Vector2d(0.003, 0.004)), 0.005, 1e-12);
  EXPECT_EQ(LoopGap(Linkage{arm}, qs, {1, 1}), 0.0);
  // Each leg reaches E, which lies within its annulus.
  for (int leg = 0; leg < 2; ++leg) {
    const LegReach r = LegAnnulus(Linkage{fb}, leg);
    const double d = (lf.s[2].b - r.base).norm();
    EXPECT_LE(d, r.outer);
    EXPECT_GE(d, r.inner);
  }
  EXPECT_EQ(LegAnnulus(Linkage{arm}, 0).outer, arm.l1 + arm.l2);
}

// Kinetic energy of rods sampled point by point: sum of m/n |v|^2 / 2 over n points per link, the points'
// velocities by central differences of Links at q -+ h q_dot.
double SampledEnergy(const Linkage& l, const std::array<double, 4>& mass, const Eigen::Vector4d& q,
                     const Eigen::Vector4d& q_dot) {
  const double h = 1e-6;
  const LinkSegments lo = Links(l, q - h * q_dot), hi = Links(l, q + h * q_dot);
  const int n = 4000;
  double e = 0;
  for (int i = 0; i < lo.count; ++i) {
    for (int k = 0; k < n; ++k) {
      const double s = (k + 0.5) / n;
      const Eigen::Vector2d p0 = lo.s[i].a + s * (lo.s[i].b - lo.s[i].a);
      const Eigen::Vector2d p1 = hi.s[i].a + s * (hi.s[i].b - hi.s[i].a);
      e += 0.5 * mass[static_cast<std::size_t>(i)] / n * ((p1 - p0) / (2 * h)).squaredNorm();
    }
  }
  return e;
}

TEST(LinkageTest, LinkKineticEnergyIsTheRodsSampledEnergy) {
  const std::array<double, 4> mass{0.05, 0.08, 0.03, 0.06};
  const Linkage serial = SerialArm{};
  const Eigen::Vector4d qs(0.4, -1.1, 0, 0), ws(2.0, -3.0, 0, 0);
  EXPECT_NEAR(LinkKineticEnergy(serial, mass, qs, ws), SampledEnergy(serial, mass, qs, ws), 1e-7);
  // The five-bar's rates as its closed chain has them: E moving at 0.36 m/s through (0.05, 0.18).
  const Linkage five = FiveBar{};
  const Eigen::Vector2d e0(0.05, 0.18), v(0.3, -0.2);
  const Mode mode{1, {1, -1}, 1};
  const auto qf = SolveInverse(five, e0, mode), qa = SolveInverse(five, e0 - 1e-7 * v, mode),
             qb = SolveInverse(five, e0 + 1e-7 * v, mode);
  ASSERT_TRUE(qf && qa && qb);
  const Eigen::Vector4d wf = (*qb - *qa) / 2e-7;
  const double e = LinkKineticEnergy(five, mass, *qf, wf);
  EXPECT_GT(e, 1e-3);
  EXPECT_NEAR(e, SampledEnergy(five, mass, *qf, wf), 1e-7);
  EXPECT_EQ(LinkKineticEnergy(five, mass, *qf, Eigen::Vector4d::Zero()), 0.0);
}

TEST(LinkageTest, EndEffectorVelocityIsTheDerivativeOfItsPosition) {
  const Linkage serial = SerialArm{};
  const Eigen::Vector4d qs(0.4, -1.1, 0, 0), ws(2.0, -3.0, 0, 0);
  const double h = 1e-6;
  const Eigen::Vector2d fd_s =
      (EndEffectorPosition(serial, qs + h * ws) - EndEffectorPosition(serial, qs - h * ws)) / (2 * h);
  EXPECT_LT((EndEffectorVelocity(serial, qs, ws) - fd_s).norm(), 1e-7);
  const FiveBar fb;
  const auto c = SolveInverse(fb, {0.05, 0.18}, WorkingMode{1, 1});
  ASSERT_TRUE(c.has_value());
  const Eigen::Vector4d qf(c->theta1, c->theta2, c->theta3, c->theta4), wf(1.5, -0.7, 0.9, 2.2);
  const Linkage five = fb;
  const Eigen::Vector2d fd_f =
      (EndEffectorPosition(five, qf + h * wf) - EndEffectorPosition(five, qf - h * wf)) / (2 * h);
  EXPECT_LT((EndEffectorVelocity(five, qf, wf) - fd_f).norm(), 1e-7);
  const SingularIndices is = SingularityIndices(serial, qs), ifb = SingularityIndices(five, qf);
  EXPECT_EQ(is.j, SingularityIndex(qs.head<2>()));
  EXPECT_EQ(is.a, 0.0);
  EXPECT_EQ(ifb.a, IndexA(*c));
  EXPECT_EQ(ifb.b, IndexB(*c));
  EXPECT_EQ(ifb.j, 0.0);
}

TEST(LinkageTest, AssembleIsTheDirectKinematicsAwayFromAlignedDistalLinks) {
  const FiveBar fb;
  const Linkage five = fb;
  const Eigen::Vector2d q(2.0, 1.0);
  for (int assembly : {1, -1}) {
    const auto c = SolveDirect(fb, q, assembly);
    ASSERT_TRUE(c.has_value());
    const auto full = Assemble(five, q, assembly, 0.05);
    ASSERT_TRUE(full.has_value());
    EXPECT_EQ(*full, Eigen::Vector4d(q[0], q[1], c->theta3, c->theta4));
    EXPECT_TRUE(InAssembly(five, *full, assembly, 0.05));
    EXPECT_FALSE(InAssembly(five, *full, -assembly, 0.05));
    // A margin wider than the distal links' sine refuses it.
    EXPECT_FALSE(Assemble(five, q, assembly, std::abs(std::sin(c->theta4 - c->theta3)) + 1e-9).has_value());
  }
  EXPECT_FALSE(Assemble(five, {3.14159, 0.0}, 1, 0.0).has_value());  // elbows 0.34 m apart: cannot assemble
  const Linkage serial = SerialArm{};
  EXPECT_EQ(*Assemble(serial, q, -1, 0.5), Eigen::Vector4d(2.0, 1.0, 0, 0));
  EXPECT_TRUE(InAssembly(serial, Eigen::Vector4d(2.0, 1.0, 0, 0), -1, 0.5));
}

}  // namespace
}  // namespace kinhaptics::mechanisms
