#pragma once
/// The haptic device interface, after CHAI3D's cGenericHapticDevice. Frame D is the device's own frame:
/// x right, y up, z toward the user [m]. Open() and Close() may allocate and block (call them off the servo
/// thread); Read() and WriteForce() are servo-thread calls that never allocate, block or throw.

#include <Eigen/Core>
#include <cstdint>
#include <string_view>

namespace kinhaptics::haptics {

/// Which device: the mouse (always there), the scripted hand (headless), the OpenHaptics stylus, the Haply
/// 2DIY pantograph. The stylus and the Haply are force devices: the servo loop runs either in its one
/// force-device slot (ServoDevices::stylus) and reports the kind of the one there.
enum class DeviceKind : std::uint8_t { kMouse, kScripted, kStylus, kHaply };
std::string_view ToString(DeviceKind k);
/// The kind named by s ("mouse", "scripted", "stylus", "haply"); false for any other text.
bool ParseDeviceKind(std::string_view s, DeviceKind* k);
/// True for the kinds that sit in the servo loop's force-device slot (kStylus, kHaply).
constexpr bool IsForceDevice(DeviceKind k) { return k == DeviceKind::kStylus || k == DeviceKind::kHaply; }

/// Why a device is not usable. Codes, not strings, so that they can cross threads in a snapshot.
enum class DeviceError : std::uint8_t {
  kNone,
  kNotOpen,          ///< Open() not called or Close() called
  kLibraryNotFound,  ///< dlopen of the HD library failed
  kSymbolMissing,    ///< the HD library lacks a function we call
  kInitFailed,       ///< hdInitDevice reported an error
  kSchedulerFailed,  ///< hdStartScheduler / hdScheduleAsynchronous reported an error
  kForceError,       ///< the device reported a force error (exceeded max force, impulse, velocity)
  kCommError,        ///< the device dropped (communication error, fault)
  kOtherError,       ///< any other hdGetError code
  kPortFailed,       ///< a serial device's port cannot be opened or set up (Haply)
  kUnplugged,        ///< a serial device's port went away: EIO or end of file (Haply)
  kGarbage,          ///< a serial device sent frames that do not decode, many in a row (Haply)
  kStalled,          ///< a serial device stopped answering (Haply)
  kWrongFirmware,    ///< a serial device answers as another firmware version than the supported one (Haply)
  kNotSetUp,         ///< a serial device needs its set-up, which needs the handle parked at rest first (Haply)
};
std::string_view ToString(DeviceError e);

/// A device's datasheet.
struct DeviceInfo {
  char name[48] = "";               ///< model name, NUL-terminated
  double max_peak_force = 0;        ///< force allowed briefly [N]
  double max_continuous_force = 0;  ///< force allowed indefinitely [N]
  double max_stiffness = 0;         ///< max stable rendering stiffness at 1 kHz [N/m]
  /// The position step of one encoder count at the handle, the largest over the workspace [m]; 0: fine
  /// enough not to matter, or not on record.
  double position_resolution = 0;
  double workspace[3] = {0, 0, 0};         ///< usable workspace extents along D's x, y, z [m]
  double workspace_centre[3] = {0, 0, 0};  ///< centre of the usable workspace box in D [m]
  bool renders_force = false;              ///< false for the mouse: forces are rendered pseudo-haptically
};

/// One reading of the device, in D.
struct DeviceState {
  Eigen::Vector3d p_D = Eigen::Vector3d::Zero();  ///< stylus tip position [m]
  Eigen::Vector3d v_D = Eigen::Vector3d::Zero();  ///< stylus tip velocity [m/s]
  std::uint32_t buttons = 0;                      ///< bit 0: button 1 (catch), bit 1: button 2
  bool fresh = true;  ///< false: no new device frame since the last Read() (a scheduler gap, being ridden out)
};

/// A function a device's own scheduler calls once per frame, after reading the state and before sending the
/// force (OpenHaptics: inside the HD callback), so that a servo tick runs with no added latency.
struct FrameHook {
  void (*fn)(void* user) = nullptr;
  void* user = nullptr;
};

class Device {
 public:
  virtual ~Device() = default;
  /// Connects (may allocate, load libraries, start threads). False with error() set on failure.
  virtual bool Open() = 0;
  /// Disconnects; force output stops. Safe to call twice.
  virtual void Close() = 0;
  virtual DeviceKind kind() const = 0;
  virtual const DeviceInfo& info() const = 0;
  /// The latest state; false (state untouched) when the device is not usable: see error().
  virtual bool Read(DeviceState* state) = 0;
  /// Commands the force on the stylus in D [N]; false when the device is not usable.
  virtual bool WriteForce(const Eigen::Vector3d& f_D) = 0;
  /// kNone while usable. Readable from any thread.
  virtual DeviceError error() const = 0;
  /// True while a recoverable force error holds the forces off (OpenHaptics' hduIsForceError class:
  /// HD_WARM_MOTORS, HD_EXCEEDED_MAX_FORCE, HD_EXCEEDED_MAX_VELOCITY, HD_FORCE_ERROR); the device stays
  /// usable (error() is kNone) and the forces come back once the condition clears. Readable from any thread.
  virtual bool ForcesPaused() const { return false; }
  /// True while the device's motors are warm (OpenHaptics: HD_WARM_MOTORS was reported, or the normalised
  /// HD_MOTOR_TEMPERATURE rose above the vendor's ramp-down threshold, until it falls below the turn-off
  /// one): the device may then get at most its continuous force. Readable from any thread.
  virtual bool MotorsWarm() const { return false; }
  /// Installs (non-null; it must outlive its installation) or removes (null) the frame hook; false when the
  /// device has no scheduler of its own. Inside the hook, Read() and WriteForce() act on the current frame.
  /// Removing waits until a running hook call has returned, after which it is never called again; not a
  /// servo-thread call.
  virtual bool SetFrameHook(const FrameHook* hook) {
    (void)hook;
    return false;
  }
};

}  // namespace kinhaptics::haptics
