// Tests mapping.cpp: device workspace <-> scene plane (scale, offset, axes) and the virtual plane force.
#include "kinhaptics/haptics/mapping.h"

#include <gtest/gtest.h>

namespace kinhaptics::haptics {
namespace {

constexpr double kTol = 1e-12;  // pure arithmetic on values of order 1

TEST(MappingTest, DeviceXRightYUpMapToSceneXY) {
  WorkspaceMapping m;
  m.scale = 2.0;
  m.offset_W = {0.1, -0.2};
  const Eigen::Vector2d p = DeviceToScene(m, {0.01, 0.02, 0.5});
  EXPECT_NEAR(p.x(), 0.1 + 0.02, kTol);
  EXPECT_NEAR(p.y(), -0.2 + 0.04, kTol);
  const Eigen::Vector2d v = DeviceVelocityToScene(m, {1.0, -1.0, 3.0});
  EXPECT_NEAR(v.x(), 2.0, kTol);
  EXPECT_NEAR(v.y(), -2.0, kTol);
}

TEST(MappingTest, SceneToDeviceInvertsDeviceToSceneOnThePlane) {
  WorkspaceMapping m;
  m.scale = 2.5;
  m.offset_W = {0.05, 0.2};
  const Eigen::Vector3d p_D = SceneToDevice(m, {0.3, -0.1});
  EXPECT_NEAR(p_D.z(), 0.0, kTol);
  const Eigen::Vector2d back = DeviceToScene(m, p_D);
  EXPECT_NEAR(back.x(), 0.3, kTol);
  EXPECT_NEAR(back.y(), -0.1, kTol);
}

TEST(MappingTest, VirtualPlanePushesTheStylusBackOntoThePlane) {
  WorkspaceMapping m;
  m.plane_stiffness = 500.0;
  m.plane_damping = 2.0;
  const Eigen::Vector3d toward_user = SceneForceToDevice(m, {0, 0}, {0, 0, 0.01}, {0, 0, 0});
  EXPECT_NEAR(toward_user.z(), -5.0, kTol);
  const Eigen::Vector3d away = SceneForceToDevice(m, {0, 0}, {0, 0, -0.002}, {0, 0, 0.5});
  EXPECT_NEAR(away.z(), 500.0 * 0.002 - 2.0 * 0.5, kTol);
  m.plane_enabled = false;
  EXPECT_EQ(SceneForceToDevice(m, {0, 0}, {0, 0, 0.01}, {0, 0, 1}).z(), 0.0);
}

TEST(MappingTest, SceneForceKeepsItsDirectionInTheDevicePlane) {
  WorkspaceMapping m;
  m.force_scale = 0.5;
  const Eigen::Vector3d f = SceneForceToDevice(m, {1.0, -2.0}, {0, 0, 0}, {0, 0, 0});
  EXPECT_NEAR(f.x(), 0.5, kTol);
  EXPECT_NEAR(f.y(), -1.0, kTol);
  EXPECT_NEAR(f.z(), 0.0, kTol);
}

TEST(MappingTest, FitMappingCoversTheSpanWithTheDeviceExtent) {
  const WorkspaceMapping m = FitMapping({0.05, 0.15}, 0.4, 0.16);
  EXPECT_NEAR(m.scale, 2.5, kTol);
  const Eigen::Vector2d right_edge = DeviceToScene(m, {0.08, 0.0, 0.0});
  EXPECT_NEAR(right_edge.x(), 0.05 + 0.2, kTol);
}

}  // namespace
}  // namespace kinhaptics::haptics
