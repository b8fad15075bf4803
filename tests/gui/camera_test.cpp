// Tests gui/src/camera.cpp: projection and ray-plane picking agree, rotation and zoom stay in range.
#include "camera.h"

#include <gtest/gtest.h>

#include <random>

namespace kinhaptics::gui {
namespace {

// Picking inverts projection up to float rounding of the 4x4 matrices (float32 MVP): 1e-5 m at 2 m.
constexpr double kPickTolerance = 1e-5;

TEST(CameraTest, PickPlaneInvertsProject) {
  const Viewport vp{0, 0, 1170, 900};
  Camera cam = DefaultCamera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.6, 0.6);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng) / 2, 0);
    const auto px = cam.Project(vp, p);
    ASSERT_TRUE(px.has_value());
    const auto back = cam.PickPlane(vp, *px);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR(back->x(), p.x(), kPickTolerance);
    EXPECT_NEAR(back->y(), p.y(), kPickTolerance);
  }
}

TEST(CameraTest, TargetProjectsToTheViewportCentre) {
  const Viewport vp{100, 50, 800, 600};
  const Camera cam = DefaultCamera();
  const auto px = cam.Project(vp, cam.target);
  ASSERT_TRUE(px.has_value());
  EXPECT_NEAR(px->x(), 500, 1e-3);
  EXPECT_NEAR(px->y(), 350, 1e-3);
}

TEST(CameraTest, NearerPointsAppearLower) {
  // The eye is on the -y side above the plane: a point nearer to it (smaller y) is drawn lower on screen.
  const Viewport vp{0, 0, 800, 600};
  const Camera cam = DefaultCamera();
  EXPECT_GT(cam.Project(vp, {0, -0.1, 0})->y(), cam.Project(vp, {0, 0.1, 0})->y());
}

TEST(CameraTest, RotationKeepsThePitchAboveThePlane) {
  Camera cam = DefaultCamera();
  cam.Rotate(0, 1e6);
  EXPECT_LT(cam.pitch, 1.5708);
  cam.Rotate(0, -1e6);
  EXPECT_GT(cam.pitch, 0.0);
  EXPECT_GT(cam.Eye().z(), 0.0);
}

TEST(CameraTest, ZoomIsBounded) {
  Camera cam = DefaultCamera();
  const double d0 = cam.distance;
  cam.Zoom(1);
  EXPECT_LT(cam.distance, d0);
  cam.Zoom(1e6);
  EXPECT_GE(cam.distance, 0.2);
  cam.Zoom(-1e6);
  EXPECT_LE(cam.distance, 20.0);
}

}  // namespace
}  // namespace kinhaptics::gui
