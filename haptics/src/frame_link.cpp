#include "kinhaptics/haptics/frame_link.h"

#include <thread>

namespace kinhaptics::haptics {
namespace {

// The link whose hook is running on this thread (Read and WriteForce then act on that frame).
thread_local const FrameLink* tls_frame_link = nullptr;

}  // namespace

bool FrameLink::RunHook(const DeviceState& s) noexcept {
  frame_force_set_ = false;
  if (hook_.load(std::memory_order_acquire) == nullptr) return false;
  // Announce, then re-check (pairs with SetHook(nullptr): store null, then wait for !in_hook_).
  in_hook_.store(true, std::memory_order_seq_cst);
  if (const FrameHook* h = hook_.load(std::memory_order_seq_cst)) {
    frame_state_ = s;
    tls_frame_link = this;
    h->fn(h->user);
    tls_frame_link = nullptr;
  }
  in_hook_.store(false, std::memory_order_seq_cst);
  return frame_force_set_;
}

void FrameLink::TakeForce(bool hooked, Eigen::Vector3d* f) noexcept {
  if (hooked) {
    *f = frame_force_;
  } else {
    force_in_.Read(f);
  }
}

bool FrameLink::ReadInFrame(DeviceState* s) const noexcept {
  if (tls_frame_link != this) return false;
  *s = frame_state_;
  return true;
}

void FrameLink::WriteForce(const Eigen::Vector3d& f_D) noexcept {
  if (tls_frame_link == this) {
    frame_force_ = f_D;
    frame_force_set_ = true;
    return;
  }
  force_in_.Write(f_D);
}

void FrameLink::SetHook(const FrameHook* hook) noexcept {
  hook_.store(hook, std::memory_order_seq_cst);
  if (hook == nullptr) {
    while (in_hook_.load(std::memory_order_seq_cst)) std::this_thread::yield();
    force_in_.Write(Eigen::Vector3d::Zero());
  }
}

void FrameLink::Reset() noexcept {
  DeviceState stale;
  state_out_.Read(&stale);
  force_in_.Write(Eigen::Vector3d::Zero());
  frame_force_set_ = false;
}

bool FrameLinkedDevice::WriteForce(const Eigen::Vector3d& f_D) {
  if (error() != DeviceError::kNone) return false;
  link_.WriteForce(f_D);
  return true;
}

bool FrameLinkedDevice::SetFrameHook(const FrameHook* hook) {
  link_.SetHook(hook);
  return true;
}

}  // namespace kinhaptics::haptics
