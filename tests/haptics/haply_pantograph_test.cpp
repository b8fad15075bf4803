// Tests haply_pantograph.cpp: the 2DIY pantograph as a five-bar (position, Jacobian, J^T F) against the stand-in
// board's own kinematics and central differences, and its force envelope.
#include "kinhaptics/haptics/haply_pantograph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "fake_haply.h"

namespace kinhaptics::haptics {
namespace {

// Positions from two independent codes agree to rounding [m].
constexpr double kPositionTol = 1e-12;
// Central differences with h = 1e-6 rad: truncation ~h^2 * 0.1 m, rounding ~1e-16 / 1e-6 [m/rad].
constexpr double kJacobianTol = 1e-8;

testing::FakeHaplyBoard BoardKinematics() { return testing::FakeHaplyBoard(testing::FakeHaplyConfig{}); }

TEST(HaplyPantographTest, FiveBarOfTheHapiVersion3Geometry) {
  const mechanisms::FiveBar fb = PantographAsFiveBar(PantographGeometry{});
  EXPECT_DOUBLE_EQ(fb.l0, 0.038);
  EXPECT_DOUBLE_EQ(fb.l1, 0.07);
  EXPECT_DOUBLE_EQ(fb.l2, 0.07);
  EXPECT_DOUBLE_EQ(fb.l3, 0.09);
  EXPECT_DOUBLE_EQ(fb.l4, 0.09);
  EXPECT_FALSE(mechanisms::Validate(fb).has_value());
}

TEST(HaplyPantographTest, PositionAndJacobianMatchTheBoardsOwnKinematicsOverTheBox) {
  const mechanisms::FiveBar fb = PantographAsFiveBar(PantographGeometry{});
  const auto board = BoardKinematics();
  const PantographBox box;
  int checked = 0;
  for (int i = 0; i <= 10; ++i) {
    for (int j = 0; j <= 10; ++j) {
      const Eigen::Vector2d p(0.019 - box.half_width + 2 * box.half_width * i / 10.0,
                              box.y_min + (box.y_max - box.y_min) * j / 10.0);
      Eigen::Vector2d q;
      ASSERT_TRUE(board.Inverse(p, &q)) << p.transpose();
      const auto pose = SolvePantograph(fb, q);
      ASSERT_TRUE(pose.has_value());
      EXPECT_LT((pose->p_PE - p).norm(), kPositionTol) << "at " << p.transpose();
      Eigen::Matrix2d J;
      ASSERT_TRUE(board.JacobianAt(q, &J));
      ASSERT_FALSE(pose->singular);
      EXPECT_LT((pose->J - J).cwiseAbs().maxCoeff(), kJacobianTol) << "at " << p.transpose();
      ++checked;
    }
  }
  EXPECT_EQ(checked, 121);
}

TEST(HaplyPantographTest, TorquesAreJTransposeF) {
  const mechanisms::FiveBar fb = PantographAsFiveBar(PantographGeometry{});
  const auto pose = SolvePantograph(fb, Eigen::Vector2d(2.2, 0.9));
  ASSERT_TRUE(pose.has_value());
  const Eigen::Vector2d f(0.7, -1.3);
  const Eigen::Vector2d tau = TorquesForForce(*pose, f);
  EXPECT_NEAR(tau[0], pose->J(0, 0) * f[0] + pose->J(1, 0) * f[1], 1e-15);
  EXPECT_NEAR(tau[1], pose->J(0, 1) * f[0] + pose->J(1, 1) * f[1], 1e-15);
  // Virtual work: tau . dq = F . dp for a small motion.
  const Eigen::Vector2d dq(1e-7, -2e-7);
  const auto moved = SolvePantograph(fb, Eigen::Vector2d(2.2, 0.9) + dq);
  ASSERT_TRUE(moved.has_value());
  EXPECT_NEAR(tau.dot(dq), f.dot(moved->p_PE - pose->p_PE), 1e-12);
}

// |B1 B2| <= d + 2 l = 0.178 m < l3 + l4 = 0.18 m: the links close for all finite angles but coincident
// elbows; angles that are not numbers give no pose.
TEST(HaplyPantographTest, AnglesThatAreNotNumbersGiveNoPose) {
  const mechanisms::FiveBar fb = PantographAsFiveBar(PantographGeometry{});
  EXPECT_FALSE(SolvePantograph(fb, Eigen::Vector2d(NAN, 0.0)).has_value());
  EXPECT_FALSE(SolvePantograph(fb, Eigen::Vector2d(0.3, INFINITY)).has_value());
  EXPECT_TRUE(SolvePantograph(fb, Eigen::Vector2d(M_PI, 0.0)).has_value());
}

TEST(HaplyPantographTest, DeviceFrameIsThePantographTurnedByPi) {
  const Eigen::Vector2d v(0.01, 0.09);
  EXPECT_EQ(PantographToDevice(v), Eigen::Vector2d(-0.01, -0.09));
  EXPECT_EQ(DeviceToPantograph(PantographToDevice(v)), v);
}

// The envelope is what every box point renders in every direction: no motor above tau_max for |F| = limit,
// and some point needs the full tau_max in some direction (the limit is not loose).
TEST(HaplyPantographTest, ForceLimitKeepsEveryMotorWithinItsTorqueAndIsTight) {
  const mechanisms::FiveBar fb = PantographAsFiveBar(PantographGeometry{});
  const PantographBox box;
  constexpr double kTau = 0.123;
  constexpr int kGrid = 21;
  const double limit = PantographForceLimit(fb, box, kTau, kGrid);
  ASSERT_GT(limit, 0.0);
  const auto board = BoardKinematics();
  double worst_ratio = 0;
  for (int i = 0; i < kGrid; ++i) {
    for (int j = 0; j < kGrid; ++j) {
      const Eigen::Vector2d p(0.5 * fb.l0 - box.half_width + 2 * box.half_width * i / (kGrid - 1.0),
                              box.y_min + (box.y_max - box.y_min) * j / (kGrid - 1.0));
      Eigen::Vector2d q;
      ASSERT_TRUE(board.Inverse(p, &q));
      const auto pose = SolvePantograph(fb, q);
      ASSERT_TRUE(pose.has_value());
      for (int k = 0; k < 360; ++k) {
        const double a = k * M_PI / 180.0;
        const Eigen::Vector2d tau = TorquesForForce(*pose, limit * Eigen::Vector2d(std::cos(a), std::sin(a)));
        worst_ratio = std::max(worst_ratio, tau.cwiseAbs().maxCoeff() / kTau);
      }
    }
  }
  EXPECT_LE(worst_ratio, 1.0 + 1e-9);
  EXPECT_GT(worst_ratio, 0.999);
}

}  // namespace
}  // namespace kinhaptics::haptics
