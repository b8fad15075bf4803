#include "kinhaptics/haptics/mapping.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

Eigen::Vector3d SceneForceToDevice(const WorkspaceMapping& m, const Eigen::Vector2d& f_W, const Eigen::Vector3d& p_D,
                                   const Eigen::Vector3d& v_D) {
  Eigen::Vector3d f_D;
  f_D.head<2>() = m.force_scale * f_W;
  f_D.z() = m.plane_enabled ? -m.plane_stiffness * p_D.z() - m.plane_damping * v_D.z() : 0.0;
  return f_D;
}

WorkspaceMapping FitStylusMapping(const Eigen::Vector2d& min_W, const Eigen::Vector2d& max_W, const DeviceInfo& info) {
  WorkspaceMapping m;
  const Eigen::Vector2d span = (max_W - min_W).cwiseAbs();
  const double ex = info.workspace[0], ey = info.workspace[1];
  double scale = 0.0;
  if (std::isfinite(ex) && ex > 0.0) scale = std::max(scale, span.x() / ex);
  if (std::isfinite(ey) && ey > 0.0) scale = std::max(scale, span.y() / ey);
  m.scale = std::isfinite(scale) && scale > 0.0 ? scale : 1.0;
  const Eigen::Vector2d centre_D(info.workspace_centre[0], info.workspace_centre[1]);
  m.offset_W = 0.5 * (min_W + max_W) - m.scale * (centre_D.allFinite() ? centre_D : Eigen::Vector2d::Zero());
  if (!m.offset_W.allFinite()) m.offset_W.setZero();
  return m;
}

double MaxSceneStiffness(const WorkspaceMapping& m, const DeviceInfo& info, double stiffness_fraction) {
  const double gain = m.scale * m.force_scale;
  const double allowed = stiffness_fraction * info.max_stiffness;
  if (!(std::isfinite(allowed) && allowed > 0.0) || !(std::isfinite(gain) && gain > 0.0)) {
    return std::numeric_limits<double>::infinity();
  }
  return allowed / gain;
}

double MaxSceneHoldStiffness(const WorkspaceMapping& m, const DeviceInfo& info) {
  const double cap = MaxSceneStiffness(m, info);
  const double gain = m.scale * m.force_scale;
  const double step = info.position_resolution;
  if (!(std::isfinite(step) && step > 0.0) || !(std::isfinite(gain) && gain > 0.0)) return cap;
  return std::min(cap, kCountForceStep / step / gain);
}

}  // namespace kinhaptics::haptics
