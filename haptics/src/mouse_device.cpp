#include "kinhaptics/haptics/mouse_device.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace kinhaptics::haptics {

MouseDevice::MouseDevice(const MouseParams& params) : params_(params) {
  std::strncpy(info_.name, "mouse", sizeof(info_.name) - 1);
  info_.renders_force = false;
}

bool MouseDevice::PushKnot(const PointerKnot& k) noexcept {
  PointerKnot q = k;
  if (!std::isfinite(q.t)) return false;
  q.t = std::max(q.t, last_knot_t_);  // the path never runs backwards
  if (!knots_.Push(q)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  last_knot_t_ = q.t;
  return true;
}

void MouseDevice::SetCursor(const Eigen::Vector2d& p_W, bool button) noexcept {
  PushKnot(PointerKnot{Now() + live_delay_.load(std::memory_order_relaxed), p_W, button, true});
}

void MouseDevice::SetLiveDelay(double seconds) noexcept {
  live_delay_.store(std::isfinite(seconds) ? std::clamp(seconds, 0.0, 1.0) : 0.0, std::memory_order_relaxed);
}

void MouseDevice::SetFrictionRatio(double r) noexcept { ratio_ = std::isfinite(r) ? std::clamp(r, 0.0, 1.0) : 1.0; }

void MouseDevice::SnapToCursor() noexcept { snap_ = true; }

bool MouseDevice::Open() {
  open_.store(true, std::memory_order_release);
  snap_ = true;
  return true;
}

void MouseDevice::Close() { open_.store(false, std::memory_order_release); }

void MouseDevice::PathAt(double t, Eigen::Vector2d* p_W, bool* button) noexcept {
  // Every knot whose time has come becomes `from`; the first one still ahead is `to`.
  constexpr double kEps = 1e-9;  // [s]
  for (;;) {
    if (!have_to_) {
      if (!knots_.Pop(&to_)) break;
      have_to_ = true;
      // Queued after the tick at its time had run: taken now, and counted.
      if (to_.t < t - params_.dt - kEps) late_.fetch_add(1, std::memory_order_relaxed);
    }
    if (to_.t > t + kEps) break;
    // A jump (a script's catch onto E, a hover elsewhere) puts the proxy there at once: a pointer that
    // teleports is not a motion to be lagged, and a press lands where the pointer is.
    if (!to_.glide) snap_ = true;
    from_ = to_;
    have_to_ = false;
  }
  *button = from_.button;
  if (have_to_ && to_.glide && to_.t > from_.t) {
    const double a = std::clamp((t - from_.t) / (to_.t - from_.t), 0.0, 1.0);
    *p_W = from_.p_W + a * (to_.p_W - from_.p_W);
  } else {
    *p_W = from_.p_W;
  }
}

bool MouseDevice::Read(DeviceState* state) {
  if (!open_.load(std::memory_order_acquire)) return false;
  const std::uint64_t n = reads_.load(std::memory_order_relaxed);
  Eigen::Vector2d cursor;
  bool button = false;
  PathAt(static_cast<double>(n) * params_.dt, &cursor, &button);
  reads_.store(n + 1, std::memory_order_release);
  const Eigen::Vector2d prev = p_proxy_;
  if (snap_ || !cursor.allFinite()) {
    if (cursor.allFinite()) p_proxy_ = cursor;
    snap_ = false;
    state->v_D.setZero();
  } else {
    // a(r) = 1 - r (1 - a_min): all the way at r = 0, a_min of the way at r = 1.
    const double a_min = 1.0 - std::exp(-params_.dt / params_.slow_time_constant);
    const double a = 1.0 - ratio_ * (1.0 - a_min);
    p_proxy_ += a * (cursor - p_proxy_);
    state->v_D.head<2>() = (p_proxy_ - prev) / params_.dt;
    state->v_D.z() = 0.0;
  }
  state->p_D = {p_proxy_.x(), p_proxy_.y(), 0.0};
  state->buttons = button ? 1u : 0u;
  return true;
}

bool MouseDevice::WriteForce(const Eigen::Vector3d&) { return open_.load(std::memory_order_acquire); }

DeviceError MouseDevice::error() const {
  return open_.load(std::memory_order_acquire) ? DeviceError::kNone : DeviceError::kNotOpen;
}

}  // namespace kinhaptics::haptics
