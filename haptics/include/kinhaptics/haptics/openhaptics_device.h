#pragma once
/// A Phantom Omni / Geomagic Touch through OpenHaptics' HDAPI, loaded at run time with dlopen so that the
/// program builds and runs where OpenHaptics is not installed. Open(): dlopen, hdInitDevice(HD_DEFAULT_DEVICE),
/// read the nominal limits (HD_NOMINAL_MAX_FORCE, _CONTINUOUS_FORCE, _STIFFNESS), hdEnable(HD_FORCE_OUTPUT),
/// hdScheduleAsynchronous(callback, HD_MAX_SCHEDULER_PRIORITY), hdStartScheduler. The callback runs once per
/// HD servo tick: hdBeginFrame, HD_CURRENT_POSITION [mm], HD_CURRENT_VELOCITY, HD_CURRENT_BUTTONS,
/// hdSetDoublev(HD_CURRENT_FORCE) [N], hdEndFrame, hdGetError. It exchanges state and force with the
/// kinhaptics servo thread through lock-free triple buffers (CHAI3D's cPhantomDevice pattern), or, with a
/// frame hook installed (SetFrameHook), runs the servo tick inside the callback itself.
/// Velocity is estimated here by finite differences through a first-order low-pass (cutoff_hz), because
/// sgn(v) friction needs a clean velocity; the device's HD_CURRENT_VELOCITY is read but not trusted.
/// Errors, as the vendor's examples treat them (ErrorHandling.c, hduIsForceError / hduIsSchedulerError):
///   - a missed frame is not a fault; a gap in the frames without an error is ridden out up to gap_timeout
///     (Read() returns the last frame with fresh = false), beyond it Read() reports kCommError;
///   - force errors (HD_WARM_MOTORS, HD_EXCEEDED_MAX_FORCE, HD_EXCEEDED_MAX_VELOCITY, HD_FORCE_ERROR) pause
///     the forces (ForcesPaused()) until force_error_clear_frames frames pass without one; the device stays
///     usable. A pause ramps the force down, never a step (the examples' PreventWarmMotors clamps from the
///     force being sent, then lowers the clamp frame by frame): while paused the callback sends at most
///     the force of its previous frame less pause_fall_rate / nominal_rate_hz (0.1 N per frame), down to
///     zero, whatever it is asked for. (HDAPI's own safety features may still cut the motors on a kick;
///     what kinhaptics commands never steps down.) Outside a pause too, the force sent falls by at most
///     that much a frame (the servo loop's own fall limit counts its ticks, which need not be these frames);
///     a fault or a non-finite force is zero at once;
///   - warm motors, as the vendor's PreventWarmMotors treats them: every frame reads HD_MOTOR_TEMPERATURE
///     (normalised, 0 room .. 1 overheat); above 0.7, or on HD_WARM_MOTORS, the motors are warm
///     (MotorsWarm()) until the hottest falls below 0.5: meanwhile the callback's clamp falls from the force
///     being sent to HD_NOMINAL_MAX_CONTINUOUS_FORCE (0.1 N a frame) and stays there, and the servo loop's
///     envelope gives no more than the continuous force and refills no peak budget;
///   - scheduler errors (HD_COMM_ERROR, HD_COMM_CONFIG_ERROR, HD_TIMER_ERROR, HD_INVALID_PRIORITY,
///     HD_SCHEDULER_FULL) fail the device (kCommError, kSchedulerFailed) and end the callback with
///     HD_CALLBACK_DONE: nothing is called on the device after it but the shutdown (Close());
///   - any other error (HD_DEVICE_FAULT, ...) fails the device; the callback sends zero from then on.
/// Last line of safety: the callback never sends a non-finite force or one above HD_NOMINAL_MAX_FORCE,
/// sends zero once failed, and ramps down to zero (0.1 N a frame) while paused.

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <string>

#include "kinhaptics/haptics/device.h"
#include "kinhaptics/haptics/frame_link.h"
#include "kinhaptics/haptics/hd_api.h"

namespace kinhaptics::haptics {

/// Most motors a device reports HD_MOTOR_TEMPERATURE for (HD_OUTPUT_DOF of a 6-DOF Phantom).
inline constexpr int kMaxMotors = 6;

struct OpenHapticsParams {
  /// dlopen path of the HD library; empty: $KINHAPTICS_HD_LIBRARY, else "libHD.so".
  std::string library;
  double velocity_cutoff_hz = 40.0;    ///< low-pass cutoff of the velocity estimate [Hz]
  double nominal_rate_hz = 1000.0;     ///< HD servo rate assumed for finite differences [Hz]
  double gap_timeout = 0.5;            ///< no new HD frame for this long -> kCommError [s]; shorter gaps ridden out
  int force_error_clear_frames = 100;  ///< frames without a force error before the forces resume [-]
  double pause_fall_rate = 100.0;      ///< a force pause ramps the sent force down this fast [N/s]
};

/// The library path Open() will use for params (the env var or default resolved).
std::string ResolveHdLibraryPath(const OpenHapticsParams& params);

class OpenHapticsDevice final : public FrameLinkedDevice {
 public:
  explicit OpenHapticsDevice(const OpenHapticsParams& params = {});
  ~OpenHapticsDevice() override;
  OpenHapticsDevice(const OpenHapticsDevice&) = delete;
  OpenHapticsDevice& operator=(const OpenHapticsDevice&) = delete;

  /// Loads the library (once: it stays loaded until the device object dies, so that a reconnect after a
  /// fault never unloads and reloads the vendor's library) and starts the HD scheduler; false with error()
  /// set (and the device closed). Reopening after a fault reads no stale frame from before it.
  bool Open() override;
  /// Stops the scheduler and disables the device; the library stays loaded for the next Open().
  void Close() override;
  DeviceKind kind() const override { return DeviceKind::kStylus; }
  /// Valid after a successful Open(): limits read from the device, workspace from
  /// HD_USABLE_WORKSPACE_DIMENSIONS.
  const DeviceInfo& info() const override { return info_; }
  /// The newest HD frame (position [m], filtered velocity [m/s], buttons) in D.
  bool Read(DeviceState* state) override;
  bool ForcesPaused() const override { return forces_paused_.load(std::memory_order_acquire); }
  bool MotorsWarm() const override { return motors_warm_.load(std::memory_order_acquire); }
  /// The hottest motor's normalised temperature in the last frame (HD_MOTOR_TEMPERATURE: 0 room, 1 overheat).
  double motor_temperature() const { return motor_temperature_.load(std::memory_order_acquire); }
  /// Times a force error paused the forces since Open().
  std::uint64_t force_pauses() const { return force_pauses_.load(std::memory_order_acquire); }
  /// The last hdGetError code seen (HD_SUCCESS when none), for messages.
  HDerror last_hd_error() const { return hd_error_.load(std::memory_order_acquire); }
  /// Number of HD frames the callback has run.
  std::uint64_t frames() const { return frames_.load(std::memory_order_acquire); }
  /// Forces off from here on (the process is about to end): for the exit guard, from any thread.
  void StopForExit();

 private:
  struct Api;
  static HDCallbackCode Callback(void* self);
  HDCallbackCode Frame();
  void Fail(DeviceError e, HDerror code);
  bool CheckHdError(DeviceError as);

  OpenHapticsParams params_;
  DeviceInfo info_;
  Api* api_ = nullptr;  // owned; function pointers from dlsym
  void* library_ = nullptr;
  void Unload();       // Close() and dlclose: the destructor, and a library that lacks a symbol
  bool LoadLibrary();  // dlopen and look every HDAPI function up
  bool InitDevice();   // hdInitDevice, limits, hdEnable, the scheduler
  HHD handle_ = hd::kInvalidHandle;
  HDSchedulerHandle schedule_ = 0;
  bool scheduler_running_ = false;
  std::atomic<HDerror> hd_error_{0};
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<bool> forces_paused_{false};
  std::atomic<bool> motors_warm_{false};
  std::atomic<double> motor_temperature_{0.0};
  int motors_ = 3;  // HD_OUTPUT_DOF, in [1, kMaxMotors]
  std::atomic<std::uint64_t> force_pauses_{0};
  int frames_since_force_error_ = 0;                     // HD thread
  Eigen::Vector3d last_sent_ = Eigen::Vector3d::Zero();  // HD thread: the force sent in the previous frame [N]
  // HD-thread state.
  bool have_prev_ = false;
  Eigen::Vector3d p_prev_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_filtered_ = Eigen::Vector3d::Zero();
  // Servo-thread state.
  std::uint64_t last_fresh_ns_ = 0;  // when Read() last saw a new frame (0: none yet since Open())
  std::uint64_t last_frame_seen_ = 0;
};

}  // namespace kinhaptics::haptics
