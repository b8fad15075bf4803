#pragma once
/// Serial RR arm (paper section 2.1). theta1 absolute, theta2 relative to link 1 (CONVENTIONS.md).

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "kinhaptics/mechanisms/frames.h"
#include "kinhaptics/mechanisms/joint_limits.h"
#include "kinhaptics/mechanisms/param_fault.h"

namespace kinhaptics::mechanisms {

/// Geometry and limits of the serial arm (parameters, never changed by a step).
struct SerialArm {
  double l1 = 0.20;                                   ///< link 1 length [m]
  double l2 = 0.15;                                   ///< link 2 length [m]
  std::array<JointLimit, 2> limits;                   ///< stops on theta1 and theta2 [rad]
  double limit_margin = 0.15;                         ///< width w over which the joint-limit index rises [rad]
  bool operator==(const SerialArm&) const = default;  ///< every field equal (a Linkage compares with it)
};

/// The first fault (length l1 index 0, l2 index 1: "must be > 0 and at most 10 [m], got -1"), or nullopt
/// when valid.
std::optional<ParamFault> Validate(const SerialArm& arm);
/// Throws std::invalid_argument with the fault in plain words (ToString) when the arm is invalid.
void ValidateOrThrow(const SerialArm& arm);

/// Position of the end-effector E in W [m] for joint angles q = (theta1, theta2) [rad].
Eigen::Vector2d EndEffectorPosition(const SerialArm& arm, const Eigen::Vector2d& q);
/// Position of the elbow S in W [m].
Eigen::Vector2d ElbowPosition(const SerialArm& arm, const Eigen::Vector2d& q);

/// Joint angles (wrapped to (-pi, pi]) putting E at p_WE with posture +1 (sin theta2 >= 0) or -1;
/// nullopt outside the annulus |l1 - l2| <= |p| <= l1 + l2 (joint limits are not checked here).
std::optional<Eigen::Vector2d> SolveInverse(const SerialArm& arm, const Eigen::Vector2d& p_WE, int posture);

/// The distinct inverse solutions at p_WE: posture +1 then -1, or, on a singular circle where both postures
/// give the same angles (within kDoubleRootTol), that one solution marked singular; count 0 when unreachable.
struct SerialInverseSolutions {
  std::array<Eigen::Vector2d, 2> q{};  ///< wrapped joint angles [rad]
  std::array<bool, 2> singular{};      ///< a double root (the two postures coincide)
  int count = 0;
};
SerialInverseSolutions DistinctInverseSolutions(const SerialArm& arm, const Eigen::Vector2d& p_WE);

/// J = dp_WE/dq [m/rad].
Eigen::Matrix2d Jacobian(const SerialArm& arm, const Eigen::Vector2d& q);
/// det J = l1 l2 sin(theta2) [m^2].
double JacobianDeterminant(const SerialArm& arm, const Eigen::Vector2d& q);
/// index_j = |sin theta2| in [0, 1].
double SingularityIndex(const Eigen::Vector2d& q);
/// Posture = sign(sin theta2): +1 or -1 (+1 on the singularity).
int Posture(const Eigen::Vector2d& q);
/// Max over both joints of JointLimitIndex, in [0, 1].
double JointLimitIndex(const SerialArm& arm, const Eigen::Vector2d& q);
/// True when both joints lie within their limits.
bool WithinLimits(const SerialArm& arm, const Eigen::Vector2d& q);

}  // namespace kinhaptics::mechanisms
