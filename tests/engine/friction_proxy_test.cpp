// Tests engine/friction_proxy: stick-slip Coulomb friction without chatter (hold, slide at F(d), no flips, zero, loss).
#include "kinhaptics/engine/friction_proxy.h"

#include <gtest/gtest.h>

#include <cmath>

namespace kinhaptics::engine {
namespace {

constexpr double kDt = 1e-3;
// Force comparisons: the proxy's arithmetic is a handful of flops on O(1) N values.
constexpr double kForceTol = 1e-9;

TEST(FrictionProxyTest, HoldsAHandPushingBelowTheFrictionMagnitude) {
  FrictionProxy fp({3000.0, 0.0});
  fp.Reset({0, 0});
  const double f_max = 1.5;
  // The hand presses with a spring of its own towards x = 1 m: a push growing to 1.2 N < F(d).
  Eigen::Vector2d x(0, 0);
  Eigen::Vector2d f;
  for (int i = 0; i < 2000; ++i) {
    const double push = std::min(1.2, 1e-3 * i);
    // Quasi-static hand: moves until the friction force balances its push.
    x.x() = push / 3000.0;
    f = fp.Update(x, f_max, kDt);
    ASSERT_TRUE(fp.stuck());
    EXPECT_NEAR(f.x(), -push, kForceTol);
  }
  EXPECT_EQ(fp.anchor(), Eigen::Vector2d(0, 0));  // the anchor never moved: the hand was held
}

TEST(FrictionProxyTest, SlidesAtExactlyTheFrictionMagnitudeOpposingMotion) {
  FrictionProxy fp;
  fp.Reset({0, 0});
  const double f_max = 0.8;
  const Eigen::Vector2d dir = Eigen::Vector2d(3, -4).normalized();
  for (int i = 1; i <= 1000; ++i) {
    const Eigen::Vector2d x = dir * (1e-4 * i);  // 0.1 m/s
    const Eigen::Vector2d f = fp.Update(x, f_max, kDt);
    if (i > 10) {  // past the breakaway stretch f_max / k = 0.27 mm
      ASSERT_FALSE(fp.stuck());
      EXPECT_NEAR(f.norm(), f_max, kForceTol);
      EXPECT_NEAR(f.normalized().dot(dir), -1.0, kForceTol);
    }
  }
}

TEST(FrictionProxyTest, NeverFlipsSignAtRest) {
  FrictionProxy fp;
  fp.Reset({0, 0});
  const double f_max = 1.0;
  Eigen::Vector2d x(0, 0);
  for (int i = 0; i < 100; ++i) {
    x.x() += 1e-4;
    fp.Update(x, f_max, kDt);
  }
  // The hand stops: the force stays opposite to the past motion, with no chatter, for a long rest.
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector2d f = fp.Update(x, f_max, kDt);
    ASSERT_LT(f.x(), 0.0) << "step " << i;
    ASSERT_EQ(f.y(), 0.0);
  }
}

TEST(FrictionProxyTest, IsZeroWhenTheFrictionMagnitudeIsZero) {
  FrictionProxy fp;
  fp.Reset({0, 0});
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector2d f = fp.Update(Eigen::Vector2d(1e-3 * i, std::sin(0.1 * i)), 0.0, kDt);
    EXPECT_EQ(f, Eigen::Vector2d::Zero());
    EXPECT_FALSE(fp.stuck());
  }
}

TEST(FrictionProxyTest, DissipatesOverAClosedLoop) {
  FrictionProxy fp;
  fp.Reset({0.01, 0});
  // Work done by the friction force on X around a 1 cm circle, traversed twice: negative (a loss) and close
  // to F(d) times the path length once sliding.
  const double f_max = 0.5, r = 0.01;
  const int n = 4000;
  double work = 0;
  Eigen::Vector2d prev(r, 0);
  for (int i = 1; i <= n; ++i) {
    const double a = 4.0 * M_PI * i / n;
    const Eigen::Vector2d x(r * std::cos(a), r * std::sin(a));
    const Eigen::Vector2d f = fp.Update(x, f_max, kDt);
    work += f.dot(x - prev);
    prev = x;
  }
  const double path = 4.0 * M_PI * r;
  EXPECT_LT(work, 0.0);
  // The friction force trails the tangent a little on a curved path and sticks at the start: within 5 %.
  EXPECT_NEAR(-work, f_max * path, 0.05 * f_max * path);
}

TEST(FrictionProxyTest, NonFiniteInputGivesZeroForce) {
  FrictionProxy fp;
  fp.Reset({0, 0});
  EXPECT_EQ(fp.Update(Eigen::Vector2d(NAN, 0), 1.0, kDt), Eigen::Vector2d::Zero());
  EXPECT_EQ(fp.Update(Eigen::Vector2d(1e-3, 0), NAN, kDt), Eigen::Vector2d::Zero());
}

}  // namespace
}  // namespace kinhaptics::engine
