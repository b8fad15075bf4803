#pragma once
/// Mapping between a device frame D (x right, y up, z toward the user) [m] and the scene plane of W
/// (x, y in the plane z = 0, z out of the screen, i.e. toward the user): p_W = offset_W + scale p_D.xy.
/// A stiff virtual plane holds the 3-D stylus on the mechanism's plane: f_D.z = -k z_D - b vz_D.

#include <Eigen/Core>

#include "kinhaptics/haptics/device.h"

namespace kinhaptics::haptics {

struct WorkspaceMapping {
  double scale = 1.0;                                  ///< scene metres per device metre [-], > 0
  Eigen::Vector2d offset_W = Eigen::Vector2d::Zero();  ///< scene point of the device origin [m]
  double force_scale = 1.0;                            ///< device newtons per scene newton [-]
  double plane_stiffness = 600.0;                      ///< virtual plane spring along D's z [N/m]
  double plane_damping = 1.0;                          ///< virtual plane damper along D's z [N*s/m]
  bool plane_enabled = true;                           ///< false for planar devices (mouse)
};

/// Scene-plane position [m] of the device point p_D [m].
Eigen::Vector2d DeviceToScene(const WorkspaceMapping& m, const Eigen::Vector3d& p_D);
/// Scene-plane velocity [m/s] of the device velocity v_D [m/s].
Eigen::Vector2d DeviceVelocityToScene(const WorkspaceMapping& m, const Eigen::Vector3d& v_D);
/// Device point [m] (z = 0) shown at scene point p_W [m]: the inverse of DeviceToScene on the plane.
Eigen::Vector3d SceneToDevice(const WorkspaceMapping& m, const Eigen::Vector2d& p_W);
/// Force in D [N] for the scene force f_W [N] on the proxy plus the virtual plane at (p_D, v_D).
Eigen::Vector3d SceneForceToDevice(const WorkspaceMapping& m, const Eigen::Vector2d& f_W, const Eigen::Vector3d& p_D,
                                   const Eigen::Vector3d& v_D);

/// Mapping of a stylus onto a mechanism: the device's usable x-y workspace (info.workspace around
/// info.workspace_centre) covers the whole scene box [min_W, max_W], its centre on the box's centre, with one
/// scale for both axes (the larger of the two ratios); forces unscaled (force_scale 1), so that a friction of
/// c newtons in the scene is c newtons in the hand. A device without a workspace on record gets scale 1.
WorkspaceMapping FitStylusMapping(const Eigen::Vector2d& min_W, const Eigen::Vector2d& max_W, const DeviceInfo& info);

/// The stiffest scene spring [N/m] the device renders stably through mapping m: a scene spring k is felt
/// as k scale force_scale, kept within stiffness_fraction of info.max_stiffness (CHAI3D's rule: the world's
/// stiffness over the workspace scale). Infinity when the device has no stiffness on record.
double MaxSceneStiffness(const WorkspaceMapping& m, const DeviceInfo& info, double stiffness_fraction = 0.5);

/// The largest change of force one encoder count may make in a spring that holds the hand still [N].
inline constexpr double kCountForceStep = 0.02;

/// The stiffest scene spring [N/m] that holds a hand still without a relay: MaxSceneStiffness, and felt
/// stiffness times info.position_resolution at most kCountForceStep. A spring that one count changes by
/// more moves a relaxed grip (150-300 N/m, assumed) by a count or more, which switches the count back: the
/// force then swings between two opposite values every few ms although the hand holds still. Used for the
/// friction proxy's anchor spring (the hold); walls (the coupler) push one way and keep MaxSceneStiffness.
double MaxSceneHoldStiffness(const WorkspaceMapping& m, const DeviceInfo& info);

}  // namespace kinhaptics::haptics
