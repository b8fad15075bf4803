// Tests scripted_hand.cpp: the stylus follows its path, and it feels the force it is sent: a friction slows
// it, a friction above its push stops it, a wall blocks it; invalid params are refused.
#include "kinhaptics/haptics/scripted_hand.h"

#include <gtest/gtest.h>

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

TEST(ScriptedHandTest, FrictionAboveItsPushStopsIt) {
  // The hand pushes with at most K max_lead = 200 * 0.02 = 4 N; 5 N of friction holds it.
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
