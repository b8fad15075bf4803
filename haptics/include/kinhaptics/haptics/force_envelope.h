#pragma once
/// A device's force envelope and the friction law fitted into it. One envelope per device (stylus, Haply,
/// scripted hand; the mouse borrows the Touch's, so that its pseudo-haptic lesson is the stylus' lesson), and
/// it is applied once per tick, before the engine step:
///   1. EnvelopeLimiter::limit() is the magnitude L [N] the force sent to the device may have this tick: the
///      peak force while the peak budget lasts, then a fall to the continuous force at no more than
///      fall_rate (0.1 N per ms), never a step; back up to the peak once the budget has refilled, which
///      it does only with rest at low force (not during a force pause); warm motors hold it at the
///      continuous force until the vendor's condition clears (SetThermal);
///   2. the servo loop hands L (in scene newtons, over the mapping's force_scale) to the engine, which splits
///      it between the two parts of the force on the proxy: the friction overlay keeps the share it rendered
///      in the last step, |f_friction_prev|, and the coupler gets the rest,
///      L_c = max(0, L - |f_friction_prev|); this step's friction then gets at most L - |f_coupler|. So
///      |f_coupler| + |f_friction| <= L and nothing downstream rescales the in-plane force: the coupler force
///      the engine applies to the linkage is the coupler part of the force sent (Newton's third law across
///      the virtual coupling). The virtual plane's z force gets
///      what L leaves, sqrt(L^2 - |f_xy|^2);
///   3. the friction law is fitted once (FitFrictionLaw) so that F(d) <= c fits within the continuous force
///      with room for the coupler: F(d) keeps its shape (c scaled, f1 and f2 kept) and is never clipped.
/// Plain data and arithmetic: no allocation, never throws (Validate reports bad fields as text).

#include <cstdint>
#include <optional>
#include <string>

#include "kinhaptics/haptics/device.h"

namespace kinhaptics::haptics {

struct ForceEnvelope {
  double continuous_force = 0;  ///< force the device renders indefinitely [N]
  double peak_force = 0;        ///< force allowed briefly [N], >= continuous_force
  double peak_time = 0.2;       ///< time the force may stay above continuous_force [s]
  double stiffness = 0;         ///< max stable rendering stiffness at 1 kHz [N/m]; 0: none on record
  double fall_rate = 100.0;     ///< the limit falls from peak to continuous at most this fast [N/s]
};

/// The envelope of a 3D Systems Geomagic Touch (Phantom Omni): 0.88 N continuous, 3.3 N peak (datasheet),
/// 1.26 N/mm max stiffness (hdGetDoublev HD_NOMINAL_MAX_STIFFNESS on a Touch).
ForceEnvelope TouchEnvelope();
/// The envelope a device's datasheet gives, with peak_time [s]; a device that renders no force (the mouse)
/// or has no force on record gets TouchEnvelope() with that peak_time.
ForceEnvelope EnvelopeOf(const DeviceInfo& info, double peak_time = 0.2);
/// Error naming the field and value ("force_envelope.peak_force must be >= continuous_force ..."), or nullopt.
std::optional<std::string> Validate(const ForceEnvelope& e);

/// Share of the continuous force kept free for the coupler when fitting the friction law [-].
inline constexpr double kCouplerReserve = 0.25;

/// The scene's friction constant c fitted into an envelope.
struct FrictionFit {
  double c_scene = 0;     ///< the scene's c [N, scene]
  double c_rendered = 0;  ///< the c that is rendered [N, scene]: c_scene, or less when it did not fit
  double c_max = 0;       ///< the largest c that fits [N, scene]: (1 - kCouplerReserve) continuous / force_scale
  bool fitted = false;    ///< true when c_rendered < c_scene (the law was scaled down)
  /// c_rendered / c_scene [-] (1 when not fitted).
  double scale() const { return c_scene > 0.0 ? c_rendered / c_scene : 1.0; }
};

/// Fits c [N] into e for forces sent as force_scale device newtons per scene newton: c_rendered =
/// min(c, c_max). A non-finite or non-positive force_scale counts as 1.
FrictionFit FitFrictionLaw(double c, const ForceEnvelope& e, double force_scale = 1.0);
/// One line for people: "c = 1.5 N fitted to 0.66 N (75 % of the 0.88 N continuous force; 25 % kept for the
/// coupler)" or "c = 0.6 N rendered as set (fits within 0.66 N)".
std::string Describe(const FrictionFit& fit);

/// The time-varying limit of an envelope (the peak budget, a leaky bucket). Servo-thread object: no
/// allocation, never throws.
class EnvelopeLimiter {
 public:
  EnvelopeLimiter() = default;
  /// dt: tick [s].
  EnvelopeLimiter(const ForceEnvelope& e, double dt);

  /// The magnitude the force sent this tick may have [N]: in [continuous_force, peak_force].
  double limit() const { return limit_; }
  /// After the tick: |f_sent| [N] was sent (or the part of the limit the force used, when its parts were
  /// limited together, |f_coupler| + |f_friction| >= |f_sent|), and |f_cmd| [N] asked for. Time above the
  /// continuous force spends the budget; the fall starts early enough ((limit - continuous) / fall_rate
  /// before the budget is spent) that the force is above continuous for at most peak_time in all, from what
  /// was sent, then at fall_rate. The budget refills at the same rate while the command is within the
  /// continuous force.
  void Update(double sent_norm, double command_norm);
  /// Full budget, limit at the peak (a device (re)connect).
  void Reset();
  /// The device's thermal state, before each Update(): warm motors (Device::MotorsWarm()) spend the whole
  /// budget and hold the limit at the continuous force (falling there at fall_rate from what was sent); a
  /// force pause (Device::ForcesPaused()) refills nothing. The budget refills only with rest at low force:
  /// ticks that sent and were asked for no more than the continuous force, neither warm nor paused.
  void SetThermal(bool motors_warm, bool paused) {
    warm_ = motors_warm;
    paused_ = paused;
  }
  bool motors_warm() const { return warm_; }

  const ForceEnvelope& envelope() const { return env_; }
  /// Budget spent [s]: time above the continuous force not yet refilled.
  double over_continuous_time() const { return over_time_; }
  /// True from the moment the budget is spent until it has refilled.
  bool exhausted() const { return exhausted_; }

 private:
  ForceEnvelope env_;
  double dt_ = 1e-3;
  double limit_ = 0;
  double over_time_ = 0;
  bool exhausted_ = false;
  bool warm_ = false;
  bool paused_ = false;
};

}  // namespace kinhaptics::haptics
