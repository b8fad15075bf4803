#pragma once
/// Private to engine/: the geometry of the circular obstacles (ObstacleSet in simulation_params.h) against E and
/// the links, shared by the kinematic clamp, the step's contact report and the Bullet model. Pure arithmetic: no
/// allocation, no throw.

#include <Eigen/Core>
#include <array>

#include "kinhaptics/engine/simulation_params.h"

namespace kinhaptics::engine::internal {

/// A straight link from a to b in W [m], and the links of a configuration (mechanisms::Links).
using Segment = mechanisms::LinkSegment;
using LinkSegments = mechanisms::LinkSegments;
/// The links of configuration q (docs/CONVENTIONS.md angles as in kinematic_clamp.h: serial (t1, t2, -, -)).
inline LinkSegments Links(const SimulationParams& p, const Eigen::Vector4d& q) {
  return mechanisms::Links(p.linkage, q);
}

/// Distance from point x to the segment [a, b] [m].
double SegmentDistance(const Segment& s, const Eigen::Vector2d& x);
/// Deepest penetration of point x into a disc, max(0, r - |x - c|) [m] (0 with no discs).
double Penetration(const ObstacleSet& o, const Eigen::Vector2d& x);
/// The first disc that the segment from `from` (outside every disc) to `to` enters, and where: the fraction
/// t in [0, 1] of the segment at the entry point; false when it enters none.
bool FirstEntry(const ObstacleSet& o, const Eigen::Vector2d& from, const Eigen::Vector2d& to, int* disc, double* t);
/// True when a link segment of q passes closer than r (1 - rel_tol) to a disc's centre.
bool LinksCross(const SimulationParams& p, const Eigen::Vector4d& q, double rel_tol);
/// The disc E at p_WE (or, with collide_links, a link of q) touches within kObstacleContactTol, -1 when none.
int ContactDisc(const SimulationParams& p, const Eigen::Vector4d& q, const Eigen::Vector2d& p_WE);

}  // namespace kinhaptics::engine::internal
