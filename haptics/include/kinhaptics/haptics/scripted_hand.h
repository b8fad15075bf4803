#pragma once
/// A scripted hand holding a stylus, for headless runs, tests and benchmarks. The stylus is a point mass m_h
/// [kg] in D, held by a hand impedance (K_h, B_h) around a hand target h that walks along a polyline of
/// waypoints at a set speed; the rendered force f_D from WriteForce pushes the mass back:
///   m_h a = K_h (h - x) - B_h v + f_D   (semi-implicit Euler, one step of dt per WriteForce).
/// The target slows down as the stylus falls behind, like a hand that feels resistance: it advances at
///   speed (1 - lead / max_lead), lead = |h - x|,
/// so the hand pushes with at most K_h max_lead [N]. In steady motion at v against a resisting force F the
/// spring carries the damping and F, K_h lead = B_h v + F, and the target's rate is v, so
///   v = speed (1 - F / (K_h max_lead)) / (1 + speed B' / (K_h max_lead)),  B' = B_h - K_h dt
/// (B' is B_h less the one tick by which the target leads the step that uses it), which never exceeds
/// K_h max_lead / B' however fast the path is set: the default hand (K_h 200 N/m, B_h 8 N*s/m, max_lead 20 mm)
/// walks a 0.05 m/s path at 0.046 m/s and a 0.5 m/s one at 0.25 m/s, a firm grip (1000 N/m, 20 N*s/m,
/// 10 mm) a 0.6 m/s one at 0.28 m/s. F >= K_h max_lead stops it; a stop blocks it.
/// Each segment of the path may have its own speed (SetPath's segment_speeds): a slow approach, a fast
/// flick, a stop. A stiffer hand (larger K_h, smaller max_lead) holds the stylus closer to its target and
/// pushes harder through what resists it.

#include <Eigen/Core>
#include <vector>

#include "kinhaptics/haptics/device.h"

namespace kinhaptics::haptics {

struct ScriptedHandParams {
  double mass = 0.1;                   ///< stylus + hand mass m_h [kg]
  double stiffness = 200;              ///< hand stiffness K_h [N/m]
  double damping = 8;                  ///< hand damping B_h [N*s/m]
  double speed = 0.1;                  ///< target speed along the path [m/s]
  double max_lead = 0.02;              ///< the target stops when this far ahead of the stylus [m]
  double arrive_tol = 2e-3;            ///< done() when within this of the last waypoint [m]
  double dt = 1e-3;                    ///< servo period [s]
  double max_peak_force = 3.3;         ///< reported in info() [N] (a Touch-like stylus)
  double max_continuous_force = 0.88;  ///< reported in info() [N]
};

class ScriptedHand final : public Device {
 public:
  /// Throws std::invalid_argument naming the field for non-positive mass, stiffness, speed, dt or lead.
  explicit ScriptedHand(const ScriptedHandParams& params = {});

  /// Sets the path (not on the servo thread: it allocates). The stylus starts at waypoints[0], at rest,
  /// holding the button; an empty path leaves it where it is, released. segment_speeds [m/s]: the target's
  /// speed on segment i (waypoints i to i+1); empty: params.speed on every segment. Throws
  /// std::invalid_argument naming scripted_hand.segment_speeds when its size is not waypoints - 1 or a
  /// speed is not > 0 and finite.
  void SetPath(const std::vector<Eigen::Vector3d>& waypoints_D, const std::vector<double>& segment_speeds = {});
  /// Holds (true) or releases the button.
  void SetGrip(bool held) { grip_ = held; }

  bool Open() override;
  void Close() override;
  DeviceKind kind() const override { return DeviceKind::kScripted; }
  const DeviceInfo& info() const override { return info_; }
  bool Read(DeviceState* state) override;
  /// Integrates one dt with f_D [N] acting on the stylus.
  bool WriteForce(const Eigen::Vector3d& f_D) override;
  DeviceError error() const override { return open_ ? DeviceError::kNone : DeviceError::kNotOpen; }

  /// The hand target h in D [m].
  const Eigen::Vector3d& target() const { return target_; }
  /// Distance travelled by the target along the path [m].
  double progress() const { return progress_; }
  /// True once the target reached the last waypoint and the stylus is within arrive_tol of it.
  bool done() const;
  /// Time integrated so far [s].
  double time() const { return time_; }

 private:
  ScriptedHandParams params_;
  DeviceInfo info_;
  std::vector<Eigen::Vector3d> path_;
  std::vector<double> cumulative_;  // arc length at each waypoint [m]
  std::vector<double> speeds_;      // target speed on each segment [m/s]
  Eigen::Vector3d p_D_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_D_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  double progress_ = 0;
  double time_ = 0;
  bool grip_ = false;
  bool open_ = true;
};

}  // namespace kinhaptics::haptics
