// Orbit camera: matrices, projection and ray-plane picking.
#include "camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace kinhaptics::gui {

Eigen::Vector3d Camera::Eye() const {
  const Eigen::Vector3d dir(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
  return target + distance * dir;
}

Eigen::Matrix4f Camera::View() const {
  const Eigen::Vector3d eye = Eye();
  const Eigen::Vector3d f = (target - eye).normalized();
  const Eigen::Vector3d up(0, 0, 1);
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m.cast<float>();
}

Eigen::Matrix4f Camera::Projection(const Viewport& vp) const {
  const double aspect = vp.width / std::max(1.0, vp.height);
  const double near_m = std::max(0.01, distance * 0.05);
  const double far_m = distance * 10.0 + 10.0;
  const double t = 1.0 / std::tan(fov_y / 2);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (far_m + near_m) / (near_m - far_m);
  p(2, 3) = 2 * far_m * near_m / (near_m - far_m);
  p(3, 2) = -1;
  return p.cast<float>();
}

std::optional<Eigen::Vector2d> Camera::Project(const Viewport& vp, const Eigen::Vector3d& p_world) const {
  const Eigen::Vector4f clip = Projection(vp) * View() *
                               Eigen::Vector4f(static_cast<float>(p_world.x()), static_cast<float>(p_world.y()),
                                               static_cast<float>(p_world.z()), 1.f);
  if (clip.w() <= 1e-6f) return std::nullopt;
  const double nx = clip.x() / clip.w(), ny = clip.y() / clip.w();
  return Eigen::Vector2d(vp.x + (nx + 1) / 2 * vp.width, vp.y + (1 - ny) / 2 * vp.height);
}

std::optional<Eigen::Vector2d> Camera::PickPlane(const Viewport& vp, const Eigen::Vector2d& px, double z_plane) const {
  const double nx = 2 * (px.x() - vp.x) / vp.width - 1;
  const double ny = 1 - 2 * (px.y() - vp.y) / vp.height;
  const Eigen::Matrix4d inv = (Projection(vp) * View()).cast<double>().inverse();
  Eigen::Vector4d a = inv * Eigen::Vector4d(nx, ny, -1, 1);
  Eigen::Vector4d b = inv * Eigen::Vector4d(nx, ny, 1, 1);
  const Eigen::Vector3d pa = a.head<3>() / a.w(), pb = b.head<3>() / b.w();
  const Eigen::Vector3d d = pb - pa;
  if (std::abs(d.z()) < 1e-12) return std::nullopt;
  const double t = (z_plane - pa.z()) / d.z();
  if (t < 0) return std::nullopt;
  const Eigen::Vector3d hit = pa + t * d;
  return Eigen::Vector2d(hit.x(), hit.y());
}

double Camera::MetresPerPixel(const Viewport& vp, const Eigen::Vector3d& p_world) const {
  const double depth = std::max(1e-3, (p_world - Eye()).norm());
  return 2 * depth * std::tan(fov_y / 2) / std::max(1.0, vp.height);
}

void Camera::Rotate(double dx_px, double dy_px) {
  constexpr double kRadPerPixel = 0.005;  // a full turn over about 1250 px of drag
  yaw -= dx_px * kRadPerPixel;
  pitch = std::clamp(pitch + dy_px * kRadPerPixel, 0.05, 1.5607963267948966);
}

void Camera::Zoom(double steps) { distance = std::clamp(distance * std::exp(-0.1 * steps), 0.2, 20.0); }

Camera DefaultCamera() {
  Camera c;
  c.target = Eigen::Vector3d(0, 0.02, 0);
  c.distance = 1.75;
  return c;
}

}  // namespace kinhaptics::gui
