#pragma once
/// Kinematic against dynamic (`kinhaptics compare`): one study case run in both behaviours by the same
/// scripted hand (same path, speeds and hold; each run's hand feels its own behaviour's force), and the
/// figures that tell them apart. Every figure runs from the catch of the origin to the end of the run.

#include <iosfwd>
#include <string>
#include <vector>

#include "kinhaptics/scenes/runner.h"
#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::scenes {

/// One tick of a run, as compare keeps it (after the catch).
struct CompareSample {
  double time = 0;                                     ///< simulated time since the catch [s]
  Eigen::Vector2d p_WProxy = Eigen::Vector2d::Zero();  ///< proxy [m]
  Eigen::Vector2d p_WE = Eigen::Vector2d::Zero();      ///< end-effector [m]
  double lag = 0;                                      ///< |p_WProxy - p_WE| [m]
  double force = 0;                                    ///< |force sent to the device| [N]
  engine::Mode mode;                                   ///< the configuration's mode (posture / working, assembly)
  Eigen::Vector4d q = Eigen::Vector4d::Zero();         ///< theta1..theta4 [rad] (serial: theta3, theta4 unused)
};

/// What one behaviour did.
struct BehaviourFigures {
  RunSummary run;  ///< the runner's summary (time, path, crossings, mode changes, ...)
  /// Largest |proxy - E| [m]: the coupler's stretch (dynamic: inertia, overshoot), or where a kinematic E
  /// is held on a boundary (a stop, a parallel singularity) the proxy's separation from it.
  double lag_max_m = 0;
  /// Largest distance of E from the proxy's own path (directed Hausdorff, E path to proxy path) [m]: how far
  /// E swings out of a bend the hand took (overshoot), as opposed to trailing along it (lag).
  double off_path_max_m = 0;
  double joint_speed_max_rad_s = 0;  ///< largest |dq_i/dt| of the actuated joints (finite difference) [rad/s]
  /// Largest kinetic energy of the links as uniform rods of the scene's masses, from the joint rates [J].
  /// (The kinematic behaviour simulates no inertia: this is what its motion would carry.)
  double kinetic_energy_max_j = 0;
  /// Impulse the stops deliver beyond holding the coupler's torque, sum over ticks on a stop of
  /// |tau_limit_i + tau_coupler_i| dt [N*m*s]: the momentum a stop absorbs at an impact. Kinematic: 0 (a
  /// massless linkage stops cleanly; its stop only balances the push).
  double stop_impulse_nms = 0;
  double stop_torque_max_nm = 0;  ///< largest |tau_limit_i| [N*m]
  int assembly_flips = 0;         ///< five-bar: changes of the assembly mode sign sin(t4 - t3) [-]
  /// Ticks after the catch: every one, or for long runs (beyond 2^18) every 2nd, 4th, ... (the figures
  /// above still see every tick).
  std::vector<CompareSample> samples;
};

struct CompareResult {
  BehaviourFigures kinematic, dynamic;
  /// Largest distance from a point of either E path to the other path (Hausdorff, both paths resampled
  /// every 0.5 mm of arc length, or every 1/20000 of their length when longer) [m].
  double path_distance_max_m = 0;
  /// Largest |E_kinematic(t) - E_dynamic(t)| at the same time since the catch, over the shorter run [m].
  double same_time_distance_max_m = 0;
};

/// Runs the case (options.case_name / mechanism / timeout; options.behaviour is ignored) in both
/// behaviours. Throws std::invalid_argument as RunCase does.
CompareResult CompareCase(const Scene& scene, RunOptions options);
/// The figures as a table, one row per figure, one column per behaviour.
void PrintCompare(std::ostream& out, const CompareResult& r);
/// The figures as one JSON object {"kinematic": {...}, "dynamic": {...}, "path_distance_max_m": ...}.
std::string CompareJson(const CompareResult& r);

}  // namespace kinhaptics::scenes
