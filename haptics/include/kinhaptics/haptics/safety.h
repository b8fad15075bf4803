#pragma once
/// Force safety between the coupled step and the device, applied every tick in D [N]:
///   1. non-finite command -> zero force and a counter;
///   2. nothing held -> zero force, and the next catch must engage again;
///   3. engage (CHAI3D's CGenericTool rule): after a catch or Reset() (a device (re)connect) the output stays
///      zero until the commanded in-plane force |(fx, fy)| is below engage_threshold, then its magnitude may
///      rise by at most ramp_rate dt per tick for at least ramp_time, then the command passes once it has
///      caught up. D's z is the virtual plane's axis: a stylus caught off the plane must not keep the
///      mechanism's force from starting, so the plane force only ramps in;
///   4. the force envelope (force_envelope.h): never above the peak force; above the continuous force for at
///      most peak_time, the limit then falling to the continuous force at no more than fall_rate (a ramp,
///      never a step) until the budget has refilled, which it does while the command is within the
///      continuous force (or nothing is held);
///   5. the fall limit, on direction: no tick reduces the force along its previous direction by more than
///      fall_rate dt (0.1 N per ms), so a reversal ramps through zero and never turns round in a tick; a
///      rise (into a contact) passes at once. When what steps 1-4 leave falls faster along that direction
///      (a release, a force pause, a Reset(), a reversal of the coupler or the friction), the sent force is
///      the point on the way back to the last one whose component along it is the last magnitude less
///      fall_rate dt: a fade, acting on the hand only (like the friction overlay: the linkage feels the
///      coupler force the engine computed), reported by last_fade(). A fade lasts at most |f_prev| /
///      (fall_rate dt) ticks and is at most |f_prev| + |f_new| in size (33 ticks and 6.6 N from the Touch's
///      peak, 9 ticks from its continuous force).
///      Exceptions, safety first: a non-finite command (zero at once, counted), and a new device
///      (SetEnvelope / SetLimits: a device switch or a fall-back to the mouse after a device fault, where
///      the old device is sent zero at once by the servo loop).
/// The servo loop uses it in two halves around the engine step, so that the envelope is applied once, in
/// the engine, and seen by the linkage and the hand alike: Allowance() before the step is the magnitude the
/// force may have this tick (engage ramp and envelope); Admit() after it takes the force the engine
/// limited to it. Apply() is both halves for a force with no engine in between.
/// Never allocates, never throws.

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

#include "kinhaptics/haptics/force_envelope.h"

namespace kinhaptics::haptics {

struct SafetyParams {
  double engage_threshold = 0.25;  ///< forces start only once the command is below this [N]
  double ramp_rate = 1000.0;       ///< engage ramp slope [N/s] (1000 N/s = 1 N per ms)
  double ramp_time = 0.1;          ///< minimum duration of the slew-limited phase after an engage [s]
  double peak_time = 0.2;          ///< time allowed above the continuous force [s]
};

/// The fall limit's rule (step 5), on the force along its previous direction u = prev / |prev|: candidate
/// when candidate . u >= |prev| - max_fall, else the point of the segment from candidate to prev whose
/// component along u is |prev| - max_fall. A reversal therefore ramps through zero (max_fall a tick), while
/// a rise, or a turn that keeps the force along u, passes at once. Never allocates.
Eigen::Vector3d HoldFall(const Eigen::Vector3d& candidate, const Eigen::Vector3d& prev, double max_fall);
/// HoldFall, then at most cap in magnitude: the component along u is kept (down to cap), the part across
/// it shrinks.
Eigen::Vector3d HoldFallWithin(const Eigen::Vector3d& candidate, const Eigen::Vector3d& prev, double max_fall,
                               double cap);

enum class EngageState : std::uint8_t { kReleased, kWaiting, kRamping, kEngaged };
std::string_view ToString(EngageState s);

class ForceSafety {
 public:
  /// dt: tick [s]; peak, continuous: device limits [N] (continuous <= peak; 0 sends nothing).
  ForceSafety(const SafetyParams& params, double dt, double max_peak_force, double max_continuous_force);

  /// New device limits [N]; also Reset().
  void SetLimits(double max_peak_force, double max_continuous_force);
  /// A new envelope (its peak_time replaces params().peak_time); also Reset().
  void SetEnvelope(const ForceEnvelope& e);
  /// Forget the engagement: the next held tick waits for a small command and ramps (params rebuilt, a new
  /// mapping). The force sent before fades out at the fall rate (step 5), it is not cut.
  void Reset();
  /// After a gap in the device's frames or a force pause: the force ramps back in from what was last sent
  /// (no wait for a small command: the user is holding and the force was there before), rising at most
  /// ramp_rate dt and falling at most fall_rate dt per tick.
  void Reramp();
  /// The device's thermal state for this tick (EnvelopeLimiter::SetThermal); call before Allowance().
  void SetThermal(bool motors_warm, bool paused) { envelope_.SetThermal(motors_warm, paused); }
  bool motors_warm() const { return envelope_.motors_warm(); }
  /// The force to send [N] for the commanded f_cmd [N] with the stylus held or not: Admit(f_cmd saturated
  /// to Allowance(held), f_cmd, held).
  Eigen::Vector3d Apply(const Eigen::Vector3d& f_cmd, bool held);
  /// Before the step: the magnitude [N] the force sent this tick may have (0 when not held or waiting for a
  /// small command; the engage ramp; the envelope's limit).
  double Allowance(bool held);
  /// After the step: the force to send [N] for f_out [N], the force already limited to Allowance() (a guard
  /// rescales it if not, counted in guard_count()), and f_cmd [N], what the model asked for (it drives the
  /// engage and the budget's refill). used_norm [N]: how much of the allowance the parts of f_out used (the
  /// servo loop: |f_coupler| + |f_friction|, at least |f_out|; negative: |f_out|); the envelope's fall starts
  /// from it. Call exactly once after each Allowance().
  /// new_frame: the device consumed a frame since the last call (false: a stale reading, a scheduler gap
  /// being ridden out); the fall limit counts from the force of the last new frame, so that the force the
  /// device gets after a gap is within one tick's fall of what it got before it.
  Eigen::Vector3d Admit(const Eigen::Vector3d& f_out, const Eigen::Vector3d& f_cmd, bool held, double used_norm = -1.0,
                        bool new_frame = true);

  EngageState state() const { return state_; }
  const Eigen::Vector3d& last_output() const { return out_; }
  /// The part of last_output() the fall limit added (step 5; zero when the force fell within the rate) [N].
  const Eigen::Vector3d& last_fade() const { return fade_; }
  /// Ticks whose force the fall limit held up.
  std::uint64_t fade_count() const { return fades_; }
  std::uint64_t nonfinite_count() const { return nonfinite_; }
  std::uint64_t saturated_count() const { return saturated_; }
  /// Ticks whose f_out was above the allowance (the engine did not honour the limit): rescaled.
  std::uint64_t guard_count() const { return guard_; }
  /// Time spent above the continuous force in the current budget [s].
  double over_continuous_time() const { return envelope_.over_continuous_time(); }
  const SafetyParams& params() const { return params_; }
  const ForceEnvelope& envelope() const { return envelope_.envelope(); }
  double max_peak_force() const { return envelope_.envelope().peak_force; }
  double max_continuous_force() const { return envelope_.envelope().continuous_force; }

 private:
  SafetyParams params_;
  double dt_;
  EnvelopeLimiter envelope_;
  EngageState state_ = EngageState::kReleased;
  Eigen::Vector3d out_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d fade_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d fall_ref_ = Eigen::Vector3d::Zero();  // the output of the last new frame (step 5)
  double allowance_ = 0;
  double ramp_elapsed_ = 0;
  std::uint64_t nonfinite_ = 0;
  std::uint64_t saturated_ = 0;
  std::uint64_t guard_ = 0;
  std::uint64_t fades_ = 0;
  // Step 5: out_ = the candidate force, held up to the fall limit from the previous out_.
  void FallLimited(const Eigen::Vector3d& candidate);
};

}  // namespace kinhaptics::haptics
