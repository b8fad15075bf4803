#pragma once
/// The subset of OpenHaptics' HDAPI (hd.h / hdDefines.h, version 3.x) that kinhaptics calls, declared here
/// with the real OpenHaptics values so that nothing needs the OpenHaptics headers. The library is loaded at
/// run time (dlopen); the tests' stand-in library (tests/haptics/fake_hd) exports the same C symbols.

extern "C" {

typedef unsigned int HDuint;
typedef unsigned char HDboolean;
typedef unsigned long HDulong;
typedef unsigned short HDushort;
typedef int HDint;
typedef double HDdouble;
typedef unsigned int HDerror;
typedef unsigned int HDenum;
typedef const char* HDstring;
typedef unsigned int HHD;
typedef unsigned int HDCallbackCode;
typedef unsigned long HDSchedulerHandle;

typedef struct {
  HDerror errorCode;      // the HD_ error code
  int internalErrorCode;  // the device's own code
  HHD hHD;                // the device current when the error occurred
} HDErrorInfo;

typedef HDCallbackCode (*HDSchedulerCallback)(void* pUserData);

// Signatures of the functions we call, one typedef per symbol (looked up with dlsym).
typedef HHD (*PFN_hdInitDevice)(HDstring pConfigName);
typedef void (*PFN_hdDisableDevice)(HHD hHD);
typedef void (*PFN_hdMakeCurrentDevice)(HHD hHD);
typedef void (*PFN_hdEnable)(HDenum cap);
typedef void (*PFN_hdDisable)(HDenum cap);
typedef void (*PFN_hdStartScheduler)(void);
typedef void (*PFN_hdStopScheduler)(void);
typedef HDSchedulerHandle (*PFN_hdScheduleAsynchronous)(HDSchedulerCallback cb, void* user, HDushort priority);
typedef void (*PFN_hdUnschedule)(HDSchedulerHandle h);
typedef void (*PFN_hdBeginFrame)(HHD hHD);
typedef void (*PFN_hdEndFrame)(HHD hHD);
typedef void (*PFN_hdGetDoublev)(HDenum pname, HDdouble* params);
typedef void (*PFN_hdGetIntegerv)(HDenum pname, HDint* params);
typedef void (*PFN_hdSetDoublev)(HDenum pname, const HDdouble* params);
typedef HDErrorInfo (*PFN_hdGetError)(void);

}  // extern "C"

namespace kinhaptics::haptics::hd {

inline constexpr HDerror kSuccess = 0x0000;                  // HD_SUCCESS
inline constexpr HDerror kWarmMotors = 0x0200;               // HD_WARM_MOTORS
inline constexpr HDerror kExceededMaxForce = 0x0201;         // HD_EXCEEDED_MAX_FORCE
inline constexpr HDerror kExceededMaxForceImpulse = 0x0202;  // HD_EXCEEDED_MAX_FORCE_IMPULSE
inline constexpr HDerror kExceededMaxVelocity = 0x0203;      // HD_EXCEEDED_MAX_VELOCITY
inline constexpr HDerror kForceError = 0x0204;               // HD_FORCE_ERROR
inline constexpr HDerror kDeviceFault = 0x0300;              // HD_DEVICE_FAULT
inline constexpr HDerror kDeviceAlreadyInitiated = 0x0301;   // HD_DEVICE_ALREADY_INITIATED
inline constexpr HDerror kCommError = 0x0302;                // HD_COMM_ERROR
inline constexpr HDerror kCommConfigError = 0x0303;          // HD_COMM_CONFIG_ERROR
inline constexpr HDerror kTimerError = 0x0304;               // HD_TIMER_ERROR
inline constexpr HDerror kInvalidPriority = 0x0500;          // HD_INVALID_PRIORITY
inline constexpr HDerror kSchedulerFull = 0x0501;            // HD_SCHEDULER_FULL

inline constexpr HDenum kCurrentButtons = 0x2000;             // HD_CURRENT_BUTTONS
inline constexpr HDenum kCurrentPosition = 0x2050;            // HD_CURRENT_POSITION [mm]
inline constexpr HDenum kCurrentVelocity = 0x2051;            // HD_CURRENT_VELOCITY [mm/s]
inline constexpr HDenum kUsableWorkspaceDimensions = 0x2551;  // HD_USABLE_WORKSPACE_DIMENSIONS [mm] x6
inline constexpr HDenum kNominalMaxStiffness = 0x2602;        // HD_NOMINAL_MAX_STIFFNESS [N/mm]
inline constexpr HDenum kNominalMaxForce = 0x2603;            // HD_NOMINAL_MAX_FORCE [N]
inline constexpr HDenum kNominalMaxContinuousForce = 0x2604;  // HD_NOMINAL_MAX_CONTINUOUS_FORCE [N]
inline constexpr HDenum kMotorTemperature = 0x2605;  // HD_MOTOR_TEMPERATURE [-] x HD_OUTPUT_DOF, 0 room .. 1 overheat
inline constexpr HDenum kOutputDof = 0x2554;         // HD_OUTPUT_DOF (number of motors)
inline constexpr HDenum kCurrentForce = 0x2700;      // HD_CURRENT_FORCE [N]
inline constexpr HDenum kForceOutput = 0x4000;       // HD_FORCE_OUTPUT
inline constexpr HDenum kMaxForceClamping = 0x4001;  // HD_MAX_FORCE_CLAMPING

inline constexpr HDushort kMaxSchedulerPriority = 0xffff;  // HD_MAX_SCHEDULER_PRIORITY (USHRT_MAX)
inline constexpr HDCallbackCode kCallbackDone = 0;         // HD_CALLBACK_DONE
inline constexpr HDCallbackCode kCallbackContinue = 1;     // HD_CALLBACK_CONTINUE
inline constexpr HHD kInvalidHandle = 0xFFFFFFFF;          // HD_INVALID_HANDLE
inline constexpr HDstring kDefaultDevice = nullptr;        // HD_DEFAULT_DEVICE
inline constexpr HDint kButton1 = 1 << 0;                  // HD_DEVICE_BUTTON_1
inline constexpr HDint kButton2 = 1 << 1;                  // HD_DEVICE_BUTTON_2

}  // namespace kinhaptics::haptics::hd
