#pragma once
/// The mouse as a device: the GUI thread feeds the cursor's scene-plane point and the button; the servo
/// thread reads a *displayed proxy* that moves toward the cursor. No force reaches a hand, so the friction
/// is rendered pseudo-haptically (Lecuyer's control/display ratio): each tick the proxy covers the fraction
///   a(r) = 1 - r (1 - a_min),   r = F(d) / c in [0, 1],   a_min = 1 - exp(-dt / slow_time_constant)
/// of the way to the cursor, so it follows exactly where there is no friction (d above f1) and lags where
/// the friction is high. The GUI draws the proxy from the servo loop's snapshot (Snapshot::p_WProxy).
/// D is the scene plane itself (mapping: identity, no virtual plane).

#include <Eigen/Core>
#include <atomic>

#include "kinhaptics/haptics/device.h"
#include "kinhaptics/haptics/lockfree.h"

namespace kinhaptics::haptics {

struct MouseParams {
  double slow_time_constant = 0.25;  ///< lag time constant at r = 1 [s]
  double dt = 1e-3;                  ///< servo period [s]
};

class MouseDevice final : public Device {
 public:
  explicit MouseDevice(const MouseParams& params = {});

  /// GUI thread: the cursor's point in the scene plane [m] and whether the button is held (catch).
  void SetCursor(const Eigen::Vector2d& p_W, bool button) noexcept;
  /// Servo thread: the friction ratio r = F(d) / c [-] of the last step (clamped to [0, 1]).
  void SetFrictionRatio(double r) noexcept;
  /// Servo thread: puts the proxy on the cursor (after a reset or a device switch).
  void SnapToCursor() noexcept;

  bool Open() override;
  void Close() override;
  DeviceKind kind() const override { return DeviceKind::kMouse; }
  const DeviceInfo& info() const override { return info_; }
  /// Advances the displayed proxy one tick toward the cursor and returns it (p_D.z = 0, v_D by difference).
  bool Read(DeviceState* state) override;
  /// Accepted and ignored (no actuator); true while open.
  bool WriteForce(const Eigen::Vector3d& f_D) override;
  DeviceError error() const override;

 private:
  struct Cursor {
    Eigen::Vector2d p_W = Eigen::Vector2d::Zero();
    bool button = false;
  };
  MouseParams params_;
  DeviceInfo info_;
  TripleBuffer<Cursor> cursor_;
  std::atomic<bool> open_{true};
  // Servo-thread state.
  Cursor last_cursor_;
  Eigen::Vector2d p_proxy_ = Eigen::Vector2d::Zero();
  double ratio_ = 0;
  bool snap_ = true;
};

}  // namespace kinhaptics::haptics
