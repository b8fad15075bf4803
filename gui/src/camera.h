#pragma once
// Orbit camera over the plane of motion z = 0: projection, picking by ray-plane intersection.

#include <Eigen/Core>
#include <optional>

namespace kinhaptics::gui {

/// A pixel rectangle of the framebuffer, origin at the top-left corner [px].
struct Viewport {
  double x = 0, y = 0, width = 1, height = 1;
  bool Contains(const Eigen::Vector2d& px) const {
    return px.x() >= x && px.y() >= y && px.x() < x + width && px.y() < y + height;
  }
};

/// Orbit camera: looks at `target` from `distance` along the direction given by yaw and pitch.
struct Camera {
  Eigen::Vector3d target = Eigen::Vector3d::Zero();  ///< point looked at, in the world frame [m]
  double yaw = -1.5707963267948966;                  ///< azimuth of the eye around z [rad]; -pi/2: eye on the -y side
  double pitch = 1.05;                               ///< elevation of the eye above the plane [rad], in (0.05, pi/2)
  double distance = 1.5;                             ///< eye to target [m]
  double fov_y = 0.6;                                ///< vertical field of view [rad]

  /// Eye position in the world frame [m].
  Eigen::Vector3d Eye() const;
  /// World-to-camera matrix (OpenGL convention, column-major storage).
  Eigen::Matrix4f View() const;
  /// Perspective projection for the viewport's aspect ratio.
  Eigen::Matrix4f Projection(const Viewport& vp) const;
  /// Pixel position of a world point; nullopt when behind the eye.
  std::optional<Eigen::Vector2d> Project(const Viewport& vp, const Eigen::Vector3d& p_world) const;
  /// World point on the plane z = z_plane under a pixel; nullopt when the ray misses it.
  std::optional<Eigen::Vector2d> PickPlane(const Viewport& vp, const Eigen::Vector2d& px, double z_plane = 0) const;
  /// Size of one pixel at a world point [m/px] (for screen-constant widths).
  double MetresPerPixel(const Viewport& vp, const Eigen::Vector3d& p_world) const;

  /// Right button drag: rotate by pixel deltas.
  void Rotate(double dx_px, double dy_px);
  /// Middle button drag or wheel: zoom by a factor exp(-steps * 0.1).
  void Zoom(double steps);
};

/// The default view: both mechanisms in sight, the plane tilted toward the viewer.
Camera DefaultCamera();

}  // namespace kinhaptics::gui
