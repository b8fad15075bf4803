#include "kinhaptics/haptics/mouse_device.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace kinhaptics::haptics {

MouseDevice::MouseDevice(const MouseParams& params) : params_(params) {
  std::strncpy(info_.name, "mouse", sizeof(info_.name) - 1);
  info_.renders_force = false;
}

void MouseDevice::SetCursor(const Eigen::Vector2d& p_W, bool button) noexcept {
  cursor_.Write(Cursor{p_W, button});
}

void MouseDevice::SetFrictionRatio(double r) noexcept {
  ratio_ = std::isfinite(r) ? std::clamp(r, 0.0, 1.0) : 1.0;
}

void MouseDevice::SnapToCursor() noexcept { snap_ = true; }

bool MouseDevice::Open() {
  open_.store(true, std::memory_order_release);
  snap_ = true;
  return true;
}

void MouseDevice::Close() { open_.store(false, std::memory_order_release); }

bool MouseDevice::Read(DeviceState* state) {
  if (!open_.load(std::memory_order_acquire)) return false;
  cursor_.Read(&last_cursor_);
  const Eigen::Vector2d prev = p_proxy_;
  if (snap_ || !last_cursor_.p_W.allFinite()) {
    if (last_cursor_.p_W.allFinite()) p_proxy_ = last_cursor_.p_W;
    snap_ = false;
    state->v_D.setZero();
  } else {
    // a(r) = 1 - r (1 - a_min): all the way at r = 0, a_min of the way at r = 1.
    const double a_min = 1.0 - std::exp(-params_.dt / params_.slow_time_constant);
    const double a = 1.0 - ratio_ * (1.0 - a_min);
    p_proxy_ += a * (last_cursor_.p_W - p_proxy_);
    state->v_D.head<2>() = (p_proxy_ - prev) / params_.dt;
    state->v_D.z() = 0.0;
  }
  state->p_D = {p_proxy_.x(), p_proxy_.y(), 0.0};
  state->buttons = last_cursor_.button ? 1u : 0u;
  return true;
}

bool MouseDevice::WriteForce(const Eigen::Vector3d&) { return open_.load(std::memory_order_acquire); }

DeviceError MouseDevice::error() const {
  return open_.load(std::memory_order_acquire) ? DeviceError::kNone : DeviceError::kNotOpen;
}

}  // namespace kinhaptics::haptics
