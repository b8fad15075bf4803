#pragma once
/// The Haply 2DIY pantograph as a five-bar (mechanisms/five_bar.h). Frame P is the device's own: origin on
/// motor 1's axis, x toward motor 2, y toward the handle (the hAPI Pantograph class's frame). Motor angles
/// are the five-bar's absolute theta1 (motor 1, at A1 = (0, 0)) and theta2 (motor 2, at A2 = (d, 0)); the
/// handle E is the assembly with sign sin(t4 - t3) = +1 (E to the left of B1 -> B2, as the hAPI solves it).
/// Frame D (device.h: x right, y up on the screen) is P turned by pi: the hAPI's examples draw x_P mirrored
/// and y_P downward, so that a student facing the device from its handle side sees D as the screen shows it.
/// Nothing here allocates or throws.

#include <Eigen/Core>
#include <optional>

#include "kinhaptics/mechanisms/five_bar.h"

namespace kinhaptics::haptics {

/// Link lengths of the pantograph [m]; defaults: the hAPI's Pantograph for 2DIY hardware version 3
/// (HaplyHAPI 1.0.1: l = 0.07, L = 0.09, d = 0.038).
struct PantographGeometry {
  double proximal = 0.07;        ///< motor-to-elbow link l [m]
  double distal = 0.09;          ///< elbow-to-handle link L [m]
  double motor_spacing = 0.038;  ///< distance d between the motor axes [m]
};

/// The five-bar with l0 = d, l1 = l2 = l, l3 = l4 = L and no joint limits.
mechanisms::FiveBar PantographAsFiveBar(const PantographGeometry& g);

/// One kinematic reading of the pantograph.
struct PantographPose {
  Eigen::Vector2d p_PE = Eigen::Vector2d::Zero();  ///< handle E in P [m]
  Eigen::Matrix2d J = Eigen::Matrix2d::Zero();     ///< dp_PE / dq [m/rad]
  bool singular = true;                            ///< det A ~ 0: no J (torques for a force undefined)
  double index_a = 0;                              ///< |sin(t4 - t3)| of the device itself [-]
};

/// Handle position and Jacobian for motor angles q [rad]; nullopt when the links cannot close.
std::optional<PantographPose> SolvePantograph(const mechanisms::FiveBar& fb, const Eigen::Vector2d& q);

/// Motor torques [N*m] rendering the force f_P [N] on the handle: tau = J^T f_P.
inline Eigen::Vector2d TorquesForForce(const PantographPose& pose, const Eigen::Vector2d& f_P) {
  return pose.J.transpose() * f_P;
}

/// P -> D and back (a turn by pi: the same matrix both ways, for points, velocities and forces).
inline Eigen::Vector2d PantographToDevice(const Eigen::Vector2d& v_P) { return -v_P; }
inline Eigen::Vector2d DeviceToPantograph(const Eigen::Vector2d& v_D) { return -v_D; }

/// The usable handle box in P [m]: centred between the motors, x within +-half_width, y in [y_min, y_max].
struct PantographBox {
  double half_width = 0.05;
  double y_min = 0.06;
  double y_max = 0.12;
};

/// Force envelope over the box for a motor torque limit tau_max [N*m]: the largest |F| [N] that every point
/// of the box renders in every direction without a motor above tau_max, i.e. the minimum over a grid
/// (n x n points) of tau_max / max_i |J_(:,i)|; 0 when some grid point cannot close or is singular.
double PantographForceLimit(const mechanisms::FiveBar& fb, const PantographBox& box, double tau_max, int n = 21);
/// The handle's step for one count of either encoder (rad_per_count [rad]), the largest over the box on an
/// n x n grid: max |dp/dq_i| rad_per_count [m]; 0 when a grid point is out of reach or singular.
double PantographCountStep(const mechanisms::FiveBar& fb, const PantographBox& box, double rad_per_count, int n = 21);

}  // namespace kinhaptics::haptics
