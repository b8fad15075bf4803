#pragma once
/// One trial's measurements (paper section 4.4), taken from the catch of the origin on, sample by sample, the
/// same way for every reader: the headless runner samples every servo tick, the GUI once a frame (its
/// snapshot of the loop), and the GUI's compare ghost the ghost's output. The results log, the runner's JSON
/// summary and the GUI's Evaluation panel all hold these fields as one TrialMetrics.

#include <Eigen/Core>

namespace kinhaptics::haptics {
struct Snapshot;
}

namespace kinhaptics::evaluation {

/// Deepest penetration of E into an obstacle a trial may show and still count [m]: the dynamic contact's
/// settling depth (the kinematic behaviour holds E outside exactly).
inline constexpr double kObstacleTolerance = 1e-3;
/// The sent force counts as clipped when it differs from the intended one (the model's, before the
/// envelope) by more than this share of the rendered friction constant c [-].
inline constexpr double kForceClipFraction = 0.01;

/// What a trial measured, from the catch of the origin (the results log's columns time_s to
/// friction_scale, in that order). Before a trial starts every figure is 0.
struct TrialMetrics {
  double time_s = 0;                      ///< catching the origin to the last sample [s]
  double index_min = 0, index_max = 0;    ///< active definer d along the trajectory (1 safe, 0 singular) [-]
  double path_length_m = 0;               ///< length of E's trajectory [m]
  double force_max_n = 0;                 ///< largest force sent to the device [N]
  int obstacle_contacts = 0;              ///< times E (or a link) came into contact with an obstacle
  double obstacle_penetration_max_m = 0;  ///< deepest penetration of E into an obstacle [m]
  /// Fidelity: time the force sent differed from the intended one (the model's) by more than
  /// kForceClipFraction of the rendered c [s], and the largest force the hand missed of what the device could
  /// render: |sent - renderable|, renderable the intended force scaled down to the tick's envelope allowance
  /// (Snapshot::force_limit) [N] (docs/CONVENTIONS.md).
  double force_clipped_s = 0;
  double force_error_max_n = 0;
  /// The friction law the trial felt (the last sample's haptics::FrictionFit): the rendered c [N], and the
  /// fit scale, c rendered over the scene's c [-] (1: the scene's law as set; below 1: fitted into the
  /// device's envelope, F(d) keeping its shape).
  double felt_c_n = 0;
  double felt_scale = 1;
};

/// Accumulates TrialMetrics sample by sample. Never allocates, never throws (the runner calls it every tick).
class TrialRecorder {
 public:
  /// Starts a trial at the catch: E at p_WE at simulated time time_s [s]; index_min = 1, index_max = 0
  /// until the first sample, every other figure 0.
  void Start(double time_s, const Eigen::Vector2d& p_WE);
  /// The time a sample at simulated time time_s [s] stands for since the last one, max(0, time_s - start -
  /// metrics().time_s) [s] (the GUI's frames are not evenly spaced).
  double SinceLast(double time_s) const;
  /// One sample of the loop: E's motion, the definer, the force sent, its error against the intended force
  /// (counted as clipped for dt [s]), the engine's obstacle contact, and penetration_m, E's depth in the
  /// deepest obstacle [m] (negative outside).
  void Add(const haptics::Snapshot& s, double dt, double penetration_m);
  /// The motion alone: E at p_WE [m] with definer d [-] at simulated time time_s [s], force_n [N] the force
  /// sent (or the one that would be).
  void AddMotion(double time_s, const Eigen::Vector2d& p_WE, double definer, double force_n);

  const TrialMetrics& metrics() const { return metrics_; }
  /// In contact with an obstacle at the last sample.
  bool in_contact() const { return in_contact_; }

 private:
  TrialMetrics metrics_;
  double start_s_ = 0;
  Eigen::Vector2d last_p_WE_ = Eigen::Vector2d::Zero();
  bool in_contact_ = false;
};

}  // namespace kinhaptics::evaluation
