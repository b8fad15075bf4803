#pragma once
/// All-modes kinematics in one call: the legs' circle intersections are shared between the modes, and each
/// angle pair of a leg comes from three atan2 (phi, and the two triangle angles) instead of four, and the
/// atan2 is the inline one of fast_atan2.h. Same results as serial_arm.h / five_bar.h SolveInverse /
/// SolveDirect to rounding (a few ulps of pi); angles wrapped to (-pi, pi]; a non-finite input gives no solution.

#include <Eigen/Core>
#include <array>
#include <optional>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"

namespace kinhaptics::mechanisms {

/// Both postures of the serial arm at p_WE: [0] posture +1, [1] posture -1; nullopt outside the annulus.
std::array<std::optional<Eigen::Vector2d>, 2> SolveInverseBoth(const SerialArm& arm, const Eigen::Vector2d& p_WE);

/// The four working modes of the five-bar at p_WE, in kWorkingModes order; all nullopt when a leg cannot reach.
std::array<std::optional<FiveBarConfig>, 4> SolveInverseAll(const FiveBar& fb, const Eigen::Vector2d& p_WE);

/// Both assembly modes of the five-bar at actuated q: [0] assembly +1, [1] -1; nullopt when it cannot assemble.
std::array<std::optional<FiveBarConfig>, 2> SolveDirectBoth(const FiveBar& fb, const Eigen::Vector2d& q);

}  // namespace kinhaptics::mechanisms
