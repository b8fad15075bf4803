#pragma once
/// Aspect queries on a WorkspaceMap (workspace_map.h): are two points in the same aspect of a mode, optionally
/// avoiding circular obstacles, and if so a singularity-free polyline between them (A* on the grid, then
/// shortcut while every sample stays in the aspect). Queries allocate: call them from the GUI, not the servo loop.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::mechanisms {

/// A disk the path must avoid, in W.
struct CircleObstacle {
  Eigen::Vector2d center_W{0, 0};  ///< [m]
  double radius = 0;               ///< [m]
};

/// Outcome of a query; kFound means a path was found.
enum class PathStatus { kFound, kUnreachableOrigin, kUnreachableTarget, kDifferentAspect, kBlockedByObstacle };
const char* ToString(PathStatus status);

/// Result of SameAspect. points_W runs from the origin to the target [m], empty unless kFound.
struct AspectPath {
  PathStatus status = PathStatus::kUnreachableOrigin;
  int origin_aspect = -1;  ///< aspect of the origin in the map, -1 when unreachable
  int target_aspect = -1;
  std::vector<Eigen::Vector2d> points_W;
  double length = 0;     ///< polyline length [m]
  double min_index = 0;  ///< smallest aspect index (serial index_j; five-bar index_a index_b) along the path
};

/// Spacing of the analytic samples along a path's segments, as a fraction of the map's smaller cell side.
inline constexpr double kPathSampleFraction = 0.25;

/// Same-aspect query for posture mode (0: +1, 1: -1) of the serial arm; map must come from this arm.
/// Unreachable: the point is outside the box, out of the limits, on a singularity, or below the map's resolution.
AspectPath SameAspect(const SerialArm& arm, const WorkspaceMap& map, const Eigen::Vector2d& origin_W,
                      const Eigen::Vector2d& target_W, int mode, std::span<const CircleObstacle> obstacles = {});
/// Same-aspect query for working mode index mode (kWorkingModes order) of the five-bar; map must come from fb.
AspectPath SameAspect(const FiveBar& fb, const WorkspaceMap& map, const Eigen::Vector2d& origin_W,
                      const Eigen::Vector2d& target_W, int mode, std::span<const CircleObstacle> obstacles = {});

/// Same-aspect query in `mode` for the linkage's mechanism (map from this linkage). The five-bar's aspect must
/// also have the mode's assembly mode: an origin in an aspect of the other assembly mode gives kDifferentAspect.
AspectPath SameAspect(const Linkage& l, const WorkspaceMap& map, const Eigen::Vector2d& origin_W,
                      const Eigen::Vector2d& target_W, const Mode& mode,
                      std::span<const CircleObstacle> obstacles = {});

/// SameAspect's status and aspects without its path, for many queries on one map, mode and set of obstacles:
/// the free cells' components (SameAspect's A* moves: 8-connected, a diagonal step only between free
/// orthogonal neighbours, a cell free when it is in the aspect and its centre clear of every obstacle by half
/// a cell diagonal) are found once; a query is then two analytic points and a few neighbour lookups. Answers
/// exactly what SameAspect answers (status, origin_aspect, target_aspect; points_W empty, length and
/// min_index 0). Allocates when built; Query does not.
class AspectComponents {
 public:
  /// The components of mode index `mode` (ModeIndex order) of the map.
  AspectComponents(const WorkspaceMap& map, int mode, std::span<const CircleObstacle> obstacles);
  /// The components of `mode` for the map's mechanism; Query(Linkage) then also asks for the mode's assembly
  /// mode, as SameAspect(Linkage) does.
  AspectComponents(const WorkspaceMap& map, const Mode& mode, std::span<const CircleObstacle> obstacles);
  AspectPath Query(const SerialArm& arm, const Eigen::Vector2d& origin_W, const Eigen::Vector2d& target_W) const;
  AspectPath Query(const FiveBar& fb, const Eigen::Vector2d& origin_W, const Eigen::Vector2d& target_W) const;
  /// What SameAspect(l, map, origin_W, target_W, mode, obstacles) answers, for the mode given when built
  /// (the five-bar's assembly mode checked only when built from a Mode).
  AspectPath Query(const Linkage& l, const Eigen::Vector2d& origin_W, const Eigen::Vector2d& target_W) const;

 private:
  template <class IndexAt>
  AspectPath Run(const IndexAt& index_at, const Eigen::Vector2d& origin_W, const Eigen::Vector2d& target_W) const;
  bool InV(int c, int s, int t) const;
  bool Step(int from, int to, int s, int t) const;

  const WorkspaceMap& map_;
  int mode_;
  int assembly_ = 0;  ///< the five-bar's assembly mode asked for by Query(Linkage); 0: any
  std::vector<CircleObstacle> obstacles_;
  std::vector<int> component_;  ///< per cell: its component among the free cells of its aspect, -1 not free
};

/// Aspect index of mode at p_W computed analytically (serial index_j; five-bar index_a index_b), with the mode's
/// assembly mode (serial +1); index 0 when unreachable in the mode or out of the limits.
struct PointIndex {
  double index = 0;
  int assembly_mode = 0;
};
PointIndex AnalyticIndex(const SerialArm& arm, const Eigen::Vector2d& p_W, int mode);
PointIndex AnalyticIndex(const FiveBar& fb, const Eigen::Vector2d& p_W, int mode);

}  // namespace kinhaptics::mechanisms
