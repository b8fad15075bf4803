#include "kinhaptics/haptics/mapping.h"

namespace kinhaptics::haptics {

Eigen::Vector2d DeviceToScene(const WorkspaceMapping& m, const Eigen::Vector3d& p_D) {
  return m.offset_W + m.scale * p_D.head<2>();
}

Eigen::Vector2d DeviceVelocityToScene(const WorkspaceMapping& m, const Eigen::Vector3d& v_D) {
  return m.scale * v_D.head<2>();
}

Eigen::Vector3d SceneToDevice(const WorkspaceMapping& m, const Eigen::Vector2d& p_W) {
  const Eigen::Vector2d xy = (p_W - m.offset_W) / m.scale;
  return {xy.x(), xy.y(), 0.0};
}

Eigen::Vector3d SceneForceToDevice(const WorkspaceMapping& m, const Eigen::Vector2d& f_W,
                                   const Eigen::Vector3d& p_D, const Eigen::Vector3d& v_D) {
  Eigen::Vector3d f_D;
  f_D.head<2>() = m.force_scale * f_W;
  f_D.z() = m.plane_enabled ? -m.plane_stiffness * p_D.z() - m.plane_damping * v_D.z() : 0.0;
  return f_D;
}

WorkspaceMapping FitMapping(const Eigen::Vector2d& centre_W, double span_W, double device_extent_x) {
  WorkspaceMapping m;
  m.scale = device_extent_x > 0.0 ? span_W / device_extent_x : 1.0;
  m.offset_W = centre_W;
  return m;
}

}  // namespace kinhaptics::haptics
