#pragma once
/// Force safety between the coupled step and the device, applied every tick in D [N]:
///   1. non-finite command -> zero force and a counter;
///   2. nothing held -> zero force, and the next catch must engage again;
///   3. engage (CHAI3D's CGenericTool rule): after a catch or Reset() (a device (re)connect) the output stays
///      zero until the commanded in-plane force |(fx, fy)| is below engage_threshold, then follows the whole
///      command changing by at most ramp_rate dt per tick for at least ramp_time, then passes it through once
///      it has caught up. D's z is the virtual plane's axis: a stylus caught off the plane must not keep the
///      mechanism's force from starting, so the plane force only ramps in;
///   4. saturation: never above the device's peak force; above its continuous force for at most peak_time
///      (a leaky budget), then clamped to continuous until the budget has refilled, which it does at the
///      same rate while the command is within the continuous force (or nothing is held).
/// Never allocates, never throws.

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

namespace kinhaptics::haptics {

struct SafetyParams {
  double engage_threshold = 0.25;  ///< forces start only once the command is below this [N]
  double ramp_rate = 1000.0;       ///< engage ramp slope [N/s] (1000 N/s = 1 N per ms)
  double ramp_time = 0.1;          ///< minimum duration of the slew-limited phase after an engage [s]
  double peak_time = 0.2;          ///< time allowed above the continuous force [s]
};

enum class EngageState : std::uint8_t { kReleased, kWaiting, kRamping, kEngaged };
std::string_view ToString(EngageState s);

class ForceSafety {
 public:
  /// dt: tick [s]; peak, continuous: device limits [N] (continuous <= peak; 0 sends nothing).
  ForceSafety(const SafetyParams& params, double dt, double max_peak_force, double max_continuous_force);

  /// New device limits [N]; also Reset().
  void SetLimits(double max_peak_force, double max_continuous_force);
  /// Forget the engagement: the next held tick waits for a small command and ramps (device (re)connect).
  void Reset();
  /// The force to send [N] for the commanded f_cmd [N] with the stylus held or not.
  Eigen::Vector3d Apply(const Eigen::Vector3d& f_cmd, bool held);

  EngageState state() const { return state_; }
  const Eigen::Vector3d& last_output() const { return out_; }
  std::uint64_t nonfinite_count() const { return nonfinite_; }
  std::uint64_t saturated_count() const { return saturated_; }
  /// Time spent above the continuous force in the current budget [s].
  double over_continuous_time() const { return over_time_; }
  const SafetyParams& params() const { return params_; }
  double max_peak_force() const { return peak_; }
  double max_continuous_force() const { return continuous_; }

 private:
  SafetyParams params_;
  double dt_;
  double peak_;
  double continuous_;
  EngageState state_ = EngageState::kReleased;
  Eigen::Vector3d out_ = Eigen::Vector3d::Zero();
  double over_time_ = 0;
  double ramp_elapsed_ = 0;
  bool exhausted_ = false;
  std::uint64_t nonfinite_ = 0;
  std::uint64_t saturated_ = 0;
};

}  // namespace kinhaptics::haptics
