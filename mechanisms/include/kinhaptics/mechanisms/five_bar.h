#pragma once
/// Five-bar closed chain (paper section 2.2). All angles absolute (CONVENTIONS.md):
/// B1 = A1 + l1 (cos t1, sin t1), B2 = A2 + l2 (cos t2, sin t2), E = B1 + l3 (cos t3, sin t3) = B2 + l4 (cos t4, sin
/// t4).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "kinhaptics/mechanisms/frames.h"
#include "kinhaptics/mechanisms/joint_limits.h"
#include "kinhaptics/mechanisms/param_fault.h"

namespace kinhaptics::mechanisms {

/// Geometry and limits of the five-bar (parameters).
struct FiveBar {
  double l0 = 0.10;                                 ///< base length |A1 A2| [m]
  double l1 = 0.12;                                 ///< proximal link at A1 [m]
  double l2 = 0.12;                                 ///< proximal link at A2 [m]
  double l3 = 0.16;                                 ///< distal link from B1 [m]
  double l4 = 0.16;                                 ///< distal link from B2 [m]
  std::array<JointLimit, 2> limits;                 ///< stops on the actuated theta1 and theta2 [rad]
  double limit_margin = 0.15;                       ///< width w over which the joint-limit index rises [rad]
  bool operator==(const FiveBar&) const = default;  ///< every field equal (a Linkage compares with it)
};

/// Working mode (s1, s2) = (sign sin(t3 - t1), sign sin(t4 - t2)), each +1 or -1.
struct WorkingMode {
  int s1 = 1;
  int s2 = 1;
  bool operator==(const WorkingMode&) const = default;
};
/// The four working modes in a fixed order: (+,+), (+,-), (-,+), (-,-).
inline constexpr std::array<WorkingMode, 4> kWorkingModes{{{1, 1}, {1, -1}, {-1, 1}, {-1, -1}}};
/// Index of a working mode in kWorkingModes.
inline int WorkingModeIndex(WorkingMode m) { return (m.s1 > 0 ? 0 : 2) + (m.s2 > 0 ? 0 : 1); }

/// A full configuration: actuated (t1, t2) and passive t3, t4 [rad], all absolute.
struct FiveBarConfig {
  double theta1 = 0, theta2 = 0, theta3 = 0, theta4 = 0;
  Eigen::Vector2d Actuated() const { return {theta1, theta2}; }
};

/// The first fault, or nullopt when valid (lengths l0 ... l4, index 0 ... 4, > 0 and finite; limits valid; and
/// the chain can assemble for some actuated angles: else a fault of the lengths, index -1).
std::optional<ParamFault> Validate(const FiveBar& fb);
/// Throws std::invalid_argument with the fault in plain words (ToString) when invalid.
void ValidateOrThrow(const FiveBar& fb);

/// Elbows B1, B2 in W [m] for actuated angles q = (t1, t2).
Eigen::Vector2d ElbowB1(const FiveBar& fb, double theta1);
Eigen::Vector2d ElbowB2(const FiveBar& fb, double theta2);
/// E in W [m] of a configuration (from leg 1: B1 + l3 u3).
Eigen::Vector2d EndEffectorPosition(const FiveBar& fb, const FiveBarConfig& c);

/// Direct kinematics: the configuration for actuated q in assembly mode sign sin(t4 - t3) = assembly_mode
/// (+1 or -1); nullopt when |B1 B2| > l3 + l4 or < |l3 - l4| (cannot assemble). Angles wrapped.
std::optional<FiveBarConfig> SolveDirect(const FiveBar& fb, const Eigen::Vector2d& q, int assembly_mode);
/// Inverse kinematics: the configuration putting E at p_WE in working mode m; nullopt when a leg cannot reach.
std::optional<FiveBarConfig> SolveInverse(const FiveBar& fb, const Eigen::Vector2d& p_WE, WorkingMode m);

/// Distinct solutions of the direct or the inverse kinematics. Solutions of two modes that coincide within
/// kDoubleRootTol [rad] in every angle (a singularity: a leg stretched or folded for the working modes, the
/// distal links aligned for the assembly modes) are one double root, listed once and marked singular.
struct FiveBarSolutions {
  std::array<FiveBarConfig, 4> c{};  ///< wrapped configurations
  std::array<bool, 4> singular{};    ///< a double root
  int count = 0;
};
/// Direct kinematics at actuated q: assembly mode +1 then -1 (one singular solution when they coincide).
FiveBarSolutions DistinctDirectSolutions(const FiveBar& fb, const Eigen::Vector2d& q);
/// Inverse kinematics at p_WE, in kWorkingModes order (coinciding working modes listed once, singular).
FiveBarSolutions DistinctInverseSolutions(const FiveBar& fb, const Eigen::Vector2d& p_WE);

/// A dp = B dq with A = [[l3 cos t3, l3 sin t3], [l4 cos t4, l4 sin t4]].
Eigen::Matrix2d MatrixA(const FiveBar& fb, const FiveBarConfig& c);
/// B = diag(l1 l3 sin(t3 - t1), l2 l4 sin(t4 - t2)).
Eigen::Matrix2d MatrixB(const FiveBar& fb, const FiveBarConfig& c);
/// J = A^-1 B = dp_WE/dq [m/rad]; nullopt when |det A| <= tol (parallel singularity).
std::optional<Eigen::Matrix2d> Jacobian(const FiveBar& fb, const FiveBarConfig& c, double tol = 1e-12);
/// det A = l3 l4 sin(t4 - t3) [m^2]; det B = l1 l2 l3 l4 sin(t3 - t1) sin(t4 - t2) [m^4].
double DeterminantA(const FiveBar& fb, const FiveBarConfig& c);
double DeterminantB(const FiveBar& fb, const FiveBarConfig& c);
/// index_a = |sin(t4 - t3)|, index_b = |sin(t3 - t1) sin(t4 - t2)|, both in [0, 1].
double IndexA(const FiveBarConfig& c);
double IndexB(const FiveBarConfig& c);
/// The configuration's working mode and assembly mode (sign sin(t4 - t3)); +1 on a singularity.
WorkingMode GetWorkingMode(const FiveBarConfig& c);
int AssemblyMode(const FiveBarConfig& c);
/// Max over the actuated joints of JointLimitIndex, in [0, 1].
double JointLimitIndex(const FiveBar& fb, const FiveBarConfig& c);
bool WithinLimits(const FiveBar& fb, const FiveBarConfig& c);

}  // namespace kinhaptics::mechanisms
