#pragma once
/// Private to engine/: the kinematic behaviour's geometry. E follows a target through the inverse kinematics
/// of the current mode, held inside the feasible set: the reachable set of the posture / working mode, the
/// joint limits and (five-bar) the current assembly mode, which it never leaves (a parallel singularity is a
/// wall). At a boundary E slides along it, like a god-object; the target separates from E.
/// Configurations are 4-vectors of CONVENTIONS.md angles: serial (t1, t2, 0, 0); five-bar (t1, t2, t3, t4),
/// continuous (near the previous configuration, not wrapped). Pure arithmetic: no allocation, no throw.

#include <Eigen/Core>
#include <optional>

#include "kinhaptics/engine/simulation_params.h"

namespace kinhaptics::engine::internal {

/// Largest joint-space step [rad] accepted between two consecutive kinematic configurations: a larger one
/// means the inverse kinematics jumped across a gap in the workspace, which E may not do.
inline constexpr double kMaxJointJump = 0.5;
/// Smallest mode * sin(t4 - t3) a kinematic five-bar keeps: the parallel singularity is not crossed.
inline constexpr double kAssemblyMargin = 1e-4;

/// Position of E [m] for a configuration.
Eigen::Vector2d EndEffector(const SimulationParams& p, const Eigen::Vector4d& q);
/// Full configuration putting E at p_WE in mode, unwrapped near q_ref; nullopt when p_WE is not feasible
/// (unreachable in the mode, beyond a stop, past the assembly margin, more than kMaxJointJump from q_ref,
/// inside an obstacle, or with collide_links a link across one).
std::optional<Eigen::Vector4d> SolveFeasible(const SimulationParams& p, const Mode& mode, const Eigen::Vector2d& p_WE,
                                             const Eigen::Vector4d& q_ref);

struct ClampResult {
  Eigen::Vector4d q = Eigen::Vector4d::Zero();
  Eigen::Vector2d p_WE = Eigen::Vector2d::Zero();
  bool clamped = false;  ///< the target was not feasible; E stopped on (or slid along) the boundary
};
/// Moves E from the feasible (q_now, p_now) toward p_target, sliding along the boundary when it is hit; an
/// obstacle's rim is a boundary too (E stops where its move enters a disc and slides along the rim).
ClampResult ClampToward(const SimulationParams& p, const Mode& mode, const Eigen::Vector4d& q_now,
                        const Eigen::Vector2d& p_now, const Eigen::Vector2d& p_target);

/// Per actuated joint: +1 on its upper stop, -1 on its lower stop (within tol [rad]), 0 otherwise.
Eigen::Vector2i OnStop(const SimulationParams& p, const Eigen::Vector4d& q, double tol);

}  // namespace kinhaptics::engine::internal
