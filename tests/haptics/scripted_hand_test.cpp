// Tests scripted_hand.cpp: the stylus follows its path, and it feels the force it is sent: a friction slows
// it, a friction above its push stops it, a wall blocks it; invalid params are refused.
#include "kinhaptics/haptics/scripted_hand.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "kinhaptics/engine/friction_proxy.h"

namespace kinhaptics::haptics {
namespace {

// Runs the hand along +x for `seconds` with Coulomb friction of magnitude f_max from a friction proxy;
// returns the distance the stylus travelled [m].
double TravelWithFriction(double f_max, double seconds) {
  ScriptedHand hand;
  hand.SetPath({{0, 0, 0}, {0.2, 0, 0}});
  engine::FrictionProxy friction;
  friction.Reset({0, 0});
  DeviceState s;
  const int ticks = static_cast<int>(seconds / 1e-3);
  for (int i = 0; i < ticks; ++i) {
    hand.Read(&s);
    const Eigen::Vector2d f = friction.Update(s.p_D.head<2>(), f_max, 1e-3);
    hand.WriteForce({f.x(), f.y(), 0});
  }
  hand.Read(&s);
  return s.p_D.x();
}

TEST(ScriptedHandTest, ReachesTheEndOfItsPathWithoutForce) {
  ScriptedHand hand;
  hand.SetPath({{0, 0, 0}, {0.05, 0, 0}, {0.05, 0.05, 0}});
  DeviceState s;
  int ticks = 0;
  while (!hand.done() && ticks < 5000) {
    hand.Read(&s);
    EXPECT_EQ(s.buttons, 1u);
    hand.WriteForce(Eigen::Vector3d::Zero());
    ++ticks;
  }
  EXPECT_TRUE(hand.done());
  hand.Read(&s);
  EXPECT_NEAR(s.p_D.x(), 0.05, 2e-3);  // arrive_tol
  EXPECT_NEAR(s.p_D.y(), 0.05, 2e-3);
}

TEST(ScriptedHandTest, FrictionSlowsIt) {
  const double free = TravelWithFriction(0.0, 1.0);
  const double with_friction = TravelWithFriction(1.5, 1.0);
  EXPECT_GT(free, 0.05);
  EXPECT_LT(with_friction, 0.8 * free);
  EXPECT_GT(with_friction, 0.0);
}

// The steady speed is the header's formula, v = speed (1 - F / (K_h L)) / (1 + speed (B_h - K_h dt) / (K_h L)),
// within 1 %:
// the default hand at 0.05 and 0.5 m/s, a firm grip at 0.6 m/s, and the default hand against a constant
// 1 N push back.
TEST(ScriptedHandTest, SteadySpeedFollowsTheFormulaWithTheDamping) {
  struct Case {
    double speed, k, b, lead, f;
  };
  for (const Case& c : {Case{0.05, 200, 8, 0.02, 0}, Case{0.5, 200, 8, 0.02, 0}, Case{0.6, 1000, 20, 0.01, 0},
                        Case{0.1, 200, 8, 0.02, 1.0}}) {
    ScriptedHandParams p;
    p.speed = c.speed;
    p.stiffness = c.k;
    p.damping = c.b;
    p.max_lead = c.lead;
    ScriptedHand hand(p);
    hand.SetPath({{0, 0, 0}, {100.0, 0, 0}});
    DeviceState s;
    double x_at_1s = 0;
    for (int i = 0; i < 2000; ++i) {
      if (i == 1000) {
        hand.Read(&s);
        x_at_1s = s.p_D.x();
      }
      hand.WriteForce({-c.f, 0, 0});
    }
    hand.Read(&s);
    const double v = s.p_D.x() - x_at_1s;  // over the second second [m/s]
    const double kl = c.k * c.lead;
    const double formula = c.speed * (1.0 - c.f / kl) / (1.0 + c.speed * (c.b - c.k * p.dt) / kl);
    EXPECT_NEAR(v, formula, 0.01 * formula) << "speed " << c.speed << " K_h " << c.k << " B_h " << c.b << " F " << c.f;
  }
}

TEST(ScriptedHandTest, FrictionAboveItsPushStopsIt) {
  // The hand pushes with at most K_h max_lead = 200 * 0.02 = 4 N; 5 N of friction holds it.
  const double travelled = TravelWithFriction(5.0, 1.0);
  EXPECT_LT(travelled, 0.003);  // only the stretch of the friction spring and the hand's lead
}

TEST(ScriptedHandTest, WallBlocksIt) {
  ScriptedHand hand;
  hand.SetPath({{0, 0, 0}, {0.1, 0, 0}});
  DeviceState s;
  constexpr double kWall = 0.03, kWallStiffness = 3000.0;
  double max_x = 0;
  for (int i = 0; i < 3000; ++i) {
    hand.Read(&s);
    max_x = std::max(max_x, s.p_D.x());
    const double pen = s.p_D.x() - kWall;
    hand.WriteForce({pen > 0 ? -kWallStiffness * pen : 0.0, 0, 0});
  }
  // Penetration at most the hand's push over the wall stiffness, 4 N / 3000 N/m, plus overshoot.
  EXPECT_LT(max_x, kWall + 0.002);
  EXPECT_FALSE(hand.done());
}

TEST(ScriptedHandTest, RefusesInvalidParams) {
  ScriptedHandParams p;
  p.mass = 0;
  EXPECT_THROW(ScriptedHand{p}, std::invalid_argument);
  p = {};
  p.stiffness = -1;
  EXPECT_THROW(ScriptedHand{p}, std::invalid_argument);
  p = {};
  p.speed = 0;
  EXPECT_THROW(ScriptedHand{p}, std::invalid_argument);
  p = {};
  p.max_lead = 0;
  EXPECT_THROW(ScriptedHand{p}, std::invalid_argument);
  p = {};
  p.damping = -1;
  EXPECT_THROW(ScriptedHand{p}, std::invalid_argument);
  p = {};
  p.max_peak_force = 0.1;  // below the continuous force
  EXPECT_THROW(ScriptedHand{p}, std::invalid_argument);
}

// Time from now until the target passes x on a straight +x path, with no force on the stylus [s].
double TimeToPass(ScriptedHand& hand, double x) {
  DeviceState s;
  for (int i = 0; i < 20000; ++i) {
    if (hand.target().x() >= x) return i * 1e-3;
    hand.Read(&s);
    hand.WriteForce(Eigen::Vector3d::Zero());
  }
  return -1;
}

TEST(ScriptedHandTest, EachSegmentKeepsItsOwnSpeed) {
  // 5 cm at 0.05 m/s, then 10 cm at 0.5 m/s: the slow segment takes 1 s, the fast one a fifth of that
  // (each a little longer: the target slows while the stylus trails it, by at most lead / max_lead).
  ScriptedHand hand;
  hand.SetPath({{0, 0, 0}, {0.05, 0, 0}, {0.15, 0, 0}}, {0.05, 0.5});
  const double slow = TimeToPass(hand, 0.05 - 1e-9);
  const double fast = TimeToPass(hand, 0.15 - 1e-9);  // from where the slow segment ended
  EXPECT_GT(slow, 0.98);
  EXPECT_LT(slow, 1.3);
  EXPECT_GT(fast, 0.19);
  EXPECT_LT(fast, 0.4);
}

TEST(ScriptedHandTest, AStifferHandStaysCloserToItsTarget) {
  // The same fast path: the lead |h - x| is the hand's compliance; ten times K_h and a smaller max_lead hold
  // the stylus within a fraction of the soft hand's largest lead.
  auto max_lead = [](const ScriptedHandParams& p) {
    ScriptedHand hand(p);
    hand.SetPath({{0, 0, 0}, {0.2, 0, 0}}, {0.5});
    DeviceState s;
    double lead = 0;
    for (int i = 0; i < 2000; ++i) {
      hand.Read(&s);
      lead = std::max(lead, (hand.target() - s.p_D).norm());
      hand.WriteForce(Eigen::Vector3d::Zero());
    }
    return lead;
  };
  ScriptedHandParams soft;
  ScriptedHandParams stiff;
  stiff.stiffness = 2000;
  stiff.damping = 40;
  stiff.max_lead = 0.01;
  EXPECT_LT(max_lead(stiff), 0.5 * max_lead(soft));
}

TEST(ScriptedHandTest, RefusesBadSegmentSpeeds) {
  ScriptedHand hand;
  EXPECT_THROW(hand.SetPath({{0, 0, 0}, {0.1, 0, 0}}, {0.1, 0.2}), std::invalid_argument);  // one segment
  EXPECT_THROW(hand.SetPath({{0, 0, 0}, {0.1, 0, 0}}, {0.0}), std::invalid_argument);
  EXPECT_THROW(hand.SetPath({{0, 0, 0}, {0.1, 0, 0}}, {std::nan("")}), std::invalid_argument);
}

TEST(ScriptedHandTest, ReleasesWithAnEmptyPath) {
  ScriptedHand hand;
  hand.SetPath({});
  DeviceState s;
  hand.Read(&s);
  EXPECT_EQ(s.buttons, 0u);
  EXPECT_FALSE(hand.done());
}

}  // namespace
}  // namespace kinhaptics::haptics
