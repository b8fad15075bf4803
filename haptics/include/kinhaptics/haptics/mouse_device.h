#pragma once
/// The mouse as a device: the GUI thread feeds the pointer's path in the scene plane, the servo thread reads
/// a *displayed proxy* that moves toward the pointer. No force reaches a hand, so the friction is rendered
/// pseudo-haptically (Lecuyer's control/display ratio): each tick the proxy covers the fraction
///   a(r) = 1 - r (1 - a_min),   r = F(d) / c in [0, 1],   a_min = 1 - exp(-dt / slow_time_constant)
/// of the way to the pointer, so it follows exactly where there is no friction (d above f1) and lags where
/// the friction is high. The GUI draws the proxy from the servo loop's snapshot (Snapshot::p_WProxy).
/// D is the scene plane itself (mapping: identity, no virtual plane).
///
/// The pointer's path. The GUI sees the pointer once a frame (8 to 60 times a second), the loop reads it
/// 1000 times. So that a slow frame is not a jump of the proxy (and a trial's result does not depend on the
/// graphics rate), the pointer reaches the loop as timestamped knots on the device's own clock, the time of
/// its reads (Now(): reads x dt, the servo loop's simulated time while the mouse is active), and each Read()
/// interpolates linearly between the knot before its time and the one after:
///   - a live pointer (SetCursor) is stamped Now() + live delay: the GUI sets the delay a little above its
///     frame interval (SetLiveDelay), so that the next frame's knot is there before the loop needs it and the
///     path between frames is a straight line, at the cost of that much latency (0 in the tests: the next
///     Read takes the knot at once, as a latest-value mailbox would);
///   - a script (PushKnot) stamps its knots itself, ahead of time, on its own timeline (its moves' ends in the
///     future), so that the same script gives the same path tick for tick at any frame rate.
/// A knot is a glide (the path runs straight to it from the knot before) or a jump (the path holds the knot
/// before until its time, then jumps, and the displayed proxy with it: a teleport is not a motion to lag,
/// and a script's catch presses where E is). The button is the one of the knot before. A knot stamped before a
/// knot already sent is moved to that knot's time (the path never runs backwards); one that reaches the
/// device after its time is taken at once and counted (late_knots()).

#include <Eigen/Core>
#include <atomic>
#include <cstdint>

#include "kinhaptics/haptics/device.h"
#include "kinhaptics/haptics/lockfree.h"

namespace kinhaptics::haptics {

struct MouseParams {
  double slow_time_constant = 0.25;  ///< lag time constant at r = 1 [s]
  double dt = 1e-3;                  ///< servo period [s]
};

/// One point of the pointer's path: at device time t [s] the pointer is at p_W [m] with the button.
struct PointerKnot {
  double t = 0;
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();
  bool button = false;
  bool glide = true;  ///< reached in a straight line from the knot before (else held, then a jump)
};

class MouseDevice final : public Device {
 public:
  explicit MouseDevice(const MouseParams& params = {});

  /// GUI thread: the pointer's point in the scene plane [m] and whether the button is held (catch), now: a
  /// glide knot at Now() + the live delay.
  void SetCursor(const Eigen::Vector2d& p_W, bool button) noexcept;
  /// GUI thread: a knot of its own time (device clock, Now()); false when the knot queue is full (dropped).
  bool PushKnot(const PointerKnot& k) noexcept;
  /// GUI thread: the delay of SetCursor's knots behind Now() [s], clamped to [0, 1].
  void SetLiveDelay(double seconds) noexcept;
  /// Any thread: the device clock, the time of the next Read() [s] (reads so far x dt).
  double Now() const noexcept { return static_cast<double>(reads_.load(std::memory_order_acquire)) * params_.dt; }
  /// Any thread: the last knot's time sent by the GUI thread (-inf before the first) [s]; GUI thread only.
  double LastKnotTime() const noexcept { return last_knot_t_; }
  /// Any thread: knots that reached the servo thread after their time, and knots dropped on a full queue.
  std::uint64_t late_knots() const noexcept { return late_.load(std::memory_order_relaxed); }
  std::uint64_t dropped_knots() const noexcept { return dropped_.load(std::memory_order_relaxed); }

  /// Servo thread: the friction ratio r = F(d) / c [-] of the last step (clamped to [0, 1]).
  void SetFrictionRatio(double r) noexcept;
  /// Servo thread: puts the proxy on the pointer (after a reset or a device switch).
  void SnapToCursor() noexcept;

  bool Open() override;
  void Close() override;
  DeviceKind kind() const override { return DeviceKind::kMouse; }
  const DeviceInfo& info() const override { return info_; }
  /// Advances the clock one tick, takes the pointer's path at that time, moves the displayed proxy toward
  /// it and returns the proxy (p_D.z = 0, v_D by difference).
  bool Read(DeviceState* state) override;
  /// Accepted and ignored (no actuator); true while open.
  bool WriteForce(const Eigen::Vector3d& f_D) override;
  DeviceError error() const override;

 private:
  // The path at time t from the knots queued (servo thread).
  void PathAt(double t, Eigen::Vector2d* p_W, bool* button) noexcept;

  MouseParams params_;
  DeviceInfo info_;
  SpscQueue<PointerKnot, 1024> knots_;
  std::atomic<bool> open_{true};
  std::atomic<std::uint64_t> reads_{0};
  std::atomic<std::uint64_t> late_{0};
  std::atomic<std::uint64_t> dropped_{0};
  // GUI-thread state.
  double last_knot_t_ = -1e300;
  std::atomic<double> live_delay_{0.0};
  // Servo-thread state: the knot at or before the clock (from), and the next one (to) when queued.
  PointerKnot from_;
  PointerKnot to_;
  bool have_to_ = false;
  Eigen::Vector2d p_proxy_ = Eigen::Vector2d::Zero();
  double ratio_ = 0;
  bool snap_ = true;
};

}  // namespace kinhaptics::haptics
