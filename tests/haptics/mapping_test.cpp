// Tests mapping.cpp: device workspace <-> scene plane (scale, offset, axes) and the virtual plane force.
#include "kinhaptics/haptics/mapping.h"

#include <gtest/gtest.h>

#include <cmath>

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

DeviceInfo TouchLike() {
  DeviceInfo info;
  info.workspace[0] = 0.16;  // x from -80 to +80 mm
  info.workspace[1] = 0.12;  // y from -40 to +80 mm: the box is not centred on D's origin
  info.workspace[2] = 0.07;
  info.workspace_centre[1] = 0.02;
  info.max_stiffness = 1260.0;
  return info;
}

TEST(MappingTest, StylusMappingCoversTheWholeBoxWithTheDeviceWorkspace) {
  const DeviceInfo info = TouchLike();
  const Eigen::Vector2d lo(-0.35, -0.35), hi(0.35, 0.35);  // the serial arm's map box
  const WorkspaceMapping m = FitStylusMapping(lo, hi, info);
  // The y extent is the tighter one: 0.70 m over 0.12 m.
  EXPECT_NEAR(m.scale, 0.70 / 0.12, kTol);
  EXPECT_EQ(m.force_scale, 1.0);  // c newtons of friction in the scene are c newtons in the hand
  // The device box's corners land on or outside the scene box, its centre on the scene box's centre.
  const Eigen::Vector2d c_lo = DeviceToScene(m, {-0.08, 0.02 - 0.06, 0.0});
  const Eigen::Vector2d c_hi = DeviceToScene(m, {0.08, 0.02 + 0.06, 0.0});
  EXPECT_LE(c_lo.x(), lo.x() + kTol);
  EXPECT_LE(c_lo.y(), lo.y() + kTol);
  EXPECT_GE(c_hi.x(), hi.x() - kTol);
  EXPECT_GE(c_hi.y(), hi.y() - kTol);
  EXPECT_NEAR(c_lo.y(), lo.y(), kTol);  // tight along y
  const Eigen::Vector2d mid = DeviceToScene(m, {0.0, 0.02, 0.0});
  EXPECT_NEAR(mid.x(), 0.0, kTol);
  EXPECT_NEAR(mid.y(), 0.0, kTol);
}

TEST(MappingTest, MaxSceneStiffnessKeepsTheFeltStiffnessWithinTheDevice) {
  const DeviceInfo info = TouchLike();
  const WorkspaceMapping m = FitStylusMapping({-0.15, 0.0}, {0.25, 0.35}, info);  // scale 0.35 / 0.12
  const double k_max = MaxSceneStiffness(m, info);
  EXPECT_NEAR(k_max * m.scale * m.force_scale, 0.5 * 1260.0, 1e-9);  // felt: half the device's maximum
  EXPECT_NEAR(MaxSceneStiffness(m, info, 1.0), 2.0 * k_max, 1e-9);
  WorkspaceMapping one_to_one;
  EXPECT_NEAR(MaxSceneStiffness(one_to_one, info), 630.0, 1e-9);
  EXPECT_TRUE(std::isinf(MaxSceneStiffness(m, DeviceInfo{})));  // no stiffness on record: no cap
}

// The hold's spring: one count of the device's position changes its felt force by at most kCountForceStep,
// below the stiffness cap; a device whose resolution is not on record keeps the stiffness cap.
TEST(MappingTest, MaxSceneHoldStiffnessLetsOneCountChangeTheForceByAtMostTheCountStep) {
  DeviceInfo info = TouchLike();
  const WorkspaceMapping m = FitStylusMapping({-0.15, 0.0}, {0.25, 0.35}, info);
  EXPECT_EQ(MaxSceneHoldStiffness(m, info), MaxSceneStiffness(m, info));  // no resolution on record
  info.position_resolution = 1e-4;  // 0.1 mm: 630 N/m felt would step 0.063 N per count
  const double k_hold = MaxSceneHoldStiffness(m, info);
  EXPECT_NEAR(k_hold * m.scale * m.force_scale * info.position_resolution, kCountForceStep, 1e-12);
  EXPECT_LT(k_hold, MaxSceneStiffness(m, info));
  info.position_resolution = 1e-6;  // fine: the stiffness cap is the smaller
  EXPECT_EQ(MaxSceneHoldStiffness(m, info), MaxSceneStiffness(m, info));
}

TEST(MappingTest, StylusMappingWithoutADatasheetIsOneToOne) {
  const DeviceInfo none;  // no workspace on record
  const WorkspaceMapping m = FitStylusMapping({-0.1, -0.1}, {0.3, 0.1}, none);
  EXPECT_EQ(m.scale, 1.0);
  EXPECT_EQ(m.force_scale, 1.0);
  EXPECT_NEAR(m.offset_W.x(), 0.1, kTol);
  EXPECT_NEAR(m.offset_W.y(), 0.0, kTol);
}

}  // namespace
}  // namespace kinhaptics::haptics
