#pragma once
/// What a device with a scheduler of its own (the OpenHaptics HD callback, the Haply's I/O thread) shares with
/// the servo thread: the newest state out, the newest force in (lock-free triple buffers), and the frame hook
/// that runs a servo tick inside the device's frame, where Read and WriteForce act on that frame instead of
/// the buffers. Both backends derive from FrameLinkedDevice, which holds the link and the device's error and
/// implements WriteForce, SetFrameHook and error() on it once.
/// Threads: Publish, RunHook and TakeForce on the device's thread; ReadNewest, WriteForce and SetHook on the
/// servo thread (or, inside the hook, on the device's thread). Nothing here allocates, blocks or throws,
/// except SetHook(nullptr), which waits for a running hook to return.

#include <Eigen/Core>
#include <atomic>

#include "kinhaptics/haptics/device.h"
#include "kinhaptics/haptics/lockfree.h"

namespace kinhaptics::haptics {

class FrameLink {
 public:
  // Device thread.
  /// Publishes a new frame's state for the servo thread.
  void Publish(const DeviceState& s) noexcept { state_out_.Write(s); }
  /// Runs the installed hook (if any) with s as the frame's state; true when the hook wrote a force
  /// (TakeForce then returns it).
  bool RunHook(const DeviceState& s) noexcept;
  /// The force for the device's next output: the hook's when `hooked`, else the newest the servo thread wrote.
  void TakeForce(bool hooked, Eigen::Vector3d* f) noexcept;

  // Servo thread (or inside the hook).
  /// Inside this link's hook on this thread: *s = the frame's state, true. Otherwise false.
  bool ReadInFrame(DeviceState* s) const noexcept;
  /// The newest published state; false when nothing new since the last call (*s then repeats it).
  bool ReadNewest(DeviceState* s) noexcept { return state_out_.Read(s); }
  /// Device::WriteForce's body: the frame's force inside the hook, else queued for the next frame.
  void WriteForce(const Eigen::Vector3d& f_D) noexcept;
  /// Device::SetFrameHook's body. Removing the hook waits until a running one returns and queues zero force,
  /// so that no force from before the hook is sent (the caller writes the next).
  void SetHook(const FrameHook* hook) noexcept;
  /// Close(): no hook runs from the next frame on (without waiting for a running one).
  void DropHook() noexcept { hook_.store(nullptr, std::memory_order_seq_cst); }
  /// Open(): drops a state left from a session before and queues zero force.
  void Reset() noexcept;

 private:
  TripleBuffer<DeviceState> state_out_;     // device thread -> servo thread
  TripleBuffer<Eigen::Vector3d> force_in_;  // servo thread -> device thread
  std::atomic<const FrameHook*> hook_{nullptr};
  std::atomic<bool> in_hook_{false};
  DeviceState frame_state_;  // device thread, during a hook call
  Eigen::Vector3d frame_force_ = Eigen::Vector3d::Zero();
  bool frame_force_set_ = false;
};

/// A Device whose frames come from a scheduler of its own (the OpenHaptics HD callback, the Haply's I/O
/// thread): the FrameLink to the servo thread, the device's error, and what the device thread and the servo
/// thread share around them. Each backend writes Open, Close, Read and its device thread.
class FrameLinkedDevice : public Device {
 public:
  DeviceError error() const final { return error_.load(std::memory_order_acquire); }
  /// Servo thread (or inside the hook): f_D [N] for the device's next frame; false while in error.
  bool WriteForce(const Eigen::Vector3d& f_D) final;
  /// Runs hook->fn inside every frame of the device's thread (see Device::SetFrameHook); always true.
  bool SetFrameHook(const FrameHook* hook) final;

 protected:
  std::atomic<DeviceError> error_{DeviceError::kNotOpen};
  std::atomic<bool> exit_stop_{false};                   // the exit guard's stop: zero force from here on
  int exit_slot_ = -1;                                   // the exit guard's slot (Open() to Close())
  FrameLink link_;                                       // states out, forces in, the frame hook
  Eigen::Vector3d force_cmd_ = Eigen::Vector3d::Zero();  // device thread: the force for this frame [N]
  DeviceState last_state_;                               // servo thread: the state Read() repeats until a fresh one
};

}  // namespace kinhaptics::haptics
