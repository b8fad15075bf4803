#include "kinhaptics/haptics/openhaptics_device.h"

#include <dlfcn.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <thread>

#include "kinhaptics/haptics/exit_guard.h"
#include "kinhaptics/haptics/safety.h"

namespace kinhaptics::haptics {

struct OpenHapticsDevice::Api {
  PFN_hdInitDevice hdInitDevice = nullptr;
  PFN_hdDisableDevice hdDisableDevice = nullptr;
  PFN_hdMakeCurrentDevice hdMakeCurrentDevice = nullptr;
  PFN_hdEnable hdEnable = nullptr;
  PFN_hdStartScheduler hdStartScheduler = nullptr;
  PFN_hdStopScheduler hdStopScheduler = nullptr;
  PFN_hdScheduleAsynchronous hdScheduleAsynchronous = nullptr;
  PFN_hdUnschedule hdUnschedule = nullptr;
  PFN_hdBeginFrame hdBeginFrame = nullptr;
  PFN_hdEndFrame hdEndFrame = nullptr;
  PFN_hdGetDoublev hdGetDoublev = nullptr;
  PFN_hdGetIntegerv hdGetIntegerv = nullptr;
  PFN_hdSetDoublev hdSetDoublev = nullptr;
  PFN_hdGetError hdGetError = nullptr;
};

namespace {

constexpr double kMmToM = 1e-3;

template <typename Fn>
bool Lookup(void* lib, const char* name, Fn* fn) {
  void* sym = dlsym(lib, name);
  // POSIX guarantees that a data pointer from dlsym converts to a function pointer.
  *fn = reinterpret_cast<Fn>(sym);
  return sym != nullptr;
}

// PreventWarmMotors' thresholds on the normalised motor temperature: the clamp goes down above kWarmOn and
// comes back up below kWarmOff.
constexpr double kWarmOn = 0.7;
constexpr double kWarmOff = 0.5;

// hduIsForceError (the examples' hduError.cpp): recoverable, the forces pause.
bool IsForceError(HDerror code) {
  return code == hd::kWarmMotors || code == hd::kExceededMaxForce || code == hd::kExceededMaxVelocity ||
         code == hd::kForceError;
}

// hduIsSchedulerError: the servo loop cannot go on; the callback ends with HD_CALLBACK_DONE.
bool IsSchedulerError(HDerror code) {
  return code == hd::kCommError || code == hd::kCommConfigError || code == hd::kTimerError ||
         code == hd::kInvalidPriority || code == hd::kSchedulerFull;
}

std::uint64_t NowNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000000ull + static_cast<std::uint64_t>(ts.tv_nsec);
}

DeviceError Classify(HDerror code) {
  switch (code) {
    case hd::kWarmMotors:
    case hd::kExceededMaxForce:
    case hd::kExceededMaxForceImpulse:
    case hd::kExceededMaxVelocity:
    case hd::kForceError:
      return DeviceError::kForceError;
    case hd::kInvalidPriority:
    case hd::kSchedulerFull:
      return DeviceError::kSchedulerFailed;
    case hd::kDeviceFault:
    case hd::kCommError:
    case hd::kCommConfigError:
    case hd::kTimerError:
      return DeviceError::kCommError;
    default:
      return DeviceError::kOtherError;
  }
}

}  // namespace

std::string ResolveHdLibraryPath(const OpenHapticsParams& params) {
  if (!params.library.empty()) return params.library;
  if (const char* env = std::getenv("KINHAPTICS_HD_LIBRARY"); env != nullptr && env[0] != '\0') return env;
  return "libHD.so";
}

OpenHapticsDevice::OpenHapticsDevice(const OpenHapticsParams& params) : params_(params) {
  std::strncpy(info_.name, "OpenHaptics stylus (not open)", sizeof(info_.name) - 1);
  info_.renders_force = true;
}

OpenHapticsDevice::~OpenHapticsDevice() { Unload(); }

void OpenHapticsDevice::Fail(DeviceError e, HDerror code) {
  DeviceError expected = DeviceError::kNone;
  if (error_.compare_exchange_strong(expected, e, std::memory_order_acq_rel)) {
    hd_error_.store(code, std::memory_order_release);
  }
}

bool OpenHapticsDevice::CheckHdError(DeviceError as) {
  const HDErrorInfo info = api_->hdGetError();
  if (info.errorCode == hd::kSuccess) return true;
  hd_error_.store(info.errorCode, std::memory_order_release);
  error_.store(as, std::memory_order_release);
  return false;
}

bool OpenHapticsDevice::Open() {
  if (api_ != nullptr && handle_ != hd::kInvalidHandle && error() == DeviceError::kNone) return true;
  Close();
  hd_error_.store(hd::kSuccess, std::memory_order_release);
  if (api_ == nullptr && !LoadLibrary()) return false;
  return InitDevice();
}

bool OpenHapticsDevice::LoadLibrary() {
  const std::string path = ResolveHdLibraryPath(params_);
  library_ = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (library_ == nullptr) {
    error_.store(DeviceError::kLibraryNotFound, std::memory_order_release);
    return false;
  }
  api_ = new Api;
  bool ok = Lookup(library_, "hdInitDevice", &api_->hdInitDevice);
  ok = Lookup(library_, "hdDisableDevice", &api_->hdDisableDevice) && ok;
  ok = Lookup(library_, "hdMakeCurrentDevice", &api_->hdMakeCurrentDevice) && ok;
  ok = Lookup(library_, "hdEnable", &api_->hdEnable) && ok;
  ok = Lookup(library_, "hdStartScheduler", &api_->hdStartScheduler) && ok;
  ok = Lookup(library_, "hdStopScheduler", &api_->hdStopScheduler) && ok;
  ok = Lookup(library_, "hdScheduleAsynchronous", &api_->hdScheduleAsynchronous) && ok;
  ok = Lookup(library_, "hdUnschedule", &api_->hdUnschedule) && ok;
  ok = Lookup(library_, "hdBeginFrame", &api_->hdBeginFrame) && ok;
  ok = Lookup(library_, "hdEndFrame", &api_->hdEndFrame) && ok;
  ok = Lookup(library_, "hdGetDoublev", &api_->hdGetDoublev) && ok;
  ok = Lookup(library_, "hdGetIntegerv", &api_->hdGetIntegerv) && ok;
  ok = Lookup(library_, "hdSetDoublev", &api_->hdSetDoublev) && ok;
  ok = Lookup(library_, "hdGetError", &api_->hdGetError) && ok;
  if (!ok) {
    Unload();
    error_.store(DeviceError::kSymbolMissing, std::memory_order_release);
    return false;
  }
  return true;
}

bool OpenHapticsDevice::InitDevice() {
  // A reconnect: errors the library still holds from the failed session would fail this init.
  for (int i = 0; i < 256 && api_->hdGetError().errorCode != hd::kSuccess; ++i) {
  }
  handle_ = api_->hdInitDevice(hd::kDefaultDevice);
  if (!CheckHdError(DeviceError::kInitFailed) || handle_ == hd::kInvalidHandle) {
    const HDerror code = hd_error_.load(std::memory_order_acquire);
    handle_ = hd::kInvalidHandle;
    Close();
    error_.store(DeviceError::kInitFailed, std::memory_order_release);
    hd_error_.store(code, std::memory_order_release);
    return false;
  }
  api_->hdMakeCurrentDevice(handle_);

  // Nominal limits: HD_NOMINAL_MAX_STIFFNESS is in N/mm, the workspace in mm (min xyz, max xyz).
  double peak = 0, continuous = 0, stiffness_n_per_mm = 0;
  double workspace_mm[6] = {0, 0, 0, 0, 0, 0};
  api_->hdGetDoublev(hd::kNominalMaxForce, &peak);
  api_->hdGetDoublev(hd::kNominalMaxContinuousForce, &continuous);
  api_->hdGetDoublev(hd::kNominalMaxStiffness, &stiffness_n_per_mm);
  api_->hdGetDoublev(hd::kUsableWorkspaceDimensions, workspace_mm);
  const bool limits_ok = CheckHdError(DeviceError::kInitFailed) && std::isfinite(peak) && peak > 0 &&
                         std::isfinite(continuous) && continuous > 0 && continuous <= peak &&
                         std::isfinite(stiffness_n_per_mm) && stiffness_n_per_mm > 0;
  if (!limits_ok) {
    const HDerror code = hd_error_.load(std::memory_order_acquire);
    Close();
    error_.store(DeviceError::kInitFailed, std::memory_order_release);
    hd_error_.store(code, std::memory_order_release);
    return false;
  }
  std::strncpy(info_.name, "OpenHaptics stylus", sizeof(info_.name) - 1);
  info_.max_peak_force = peak;
  info_.max_continuous_force = continuous;
  info_.max_stiffness = stiffness_n_per_mm * 1000.0;
  for (int i = 0; i < 3; ++i) {
    const double extent = (workspace_mm[i + 3] - workspace_mm[i]) * kMmToM;
    const double centre = 0.5 * (workspace_mm[i + 3] + workspace_mm[i]) * kMmToM;
    const bool box_ok = std::isfinite(extent) && extent > 0 && std::isfinite(centre);
    info_.workspace[i] = box_ok ? extent : 0.0;
    info_.workspace_centre[i] = box_ok ? centre : 0.0;
  }

  // HD-thread state, reset while no scheduler runs.
  have_prev_ = false;
  v_filtered_.setZero();
  force_cmd_.setZero();
  last_fresh_ns_ = 0;
  forces_paused_.store(false, std::memory_order_release);
  force_pauses_.store(0, std::memory_order_release);
  motors_warm_.store(false, std::memory_order_release);
  motor_temperature_.store(0.0, std::memory_order_release);
  {
    HDint dof = 3;
    api_->hdGetIntegerv(hd::kOutputDof, &dof);
    motors_ = std::clamp(static_cast<int>(dof), 1, kMaxMotors);
    bool unknown = false;
    for (int i = 0; i < 256 && api_->hdGetError().errorCode != hd::kSuccess; ++i) unknown = true;
    if (unknown) motors_ = 3;  // a library that does not know HD_OUTPUT_DOF: a Touch's three
  }
  frames_since_force_error_ = 0;
  last_sent_.setZero();
  // Nothing from a session before (a reconnect): the servo side starts from rest, buttons up.
  link_.Reset();
  last_state_ = DeviceState{};
  frames_.store(0, std::memory_order_release);

  api_->hdEnable(hd::kForceOutput);
  if (!CheckHdError(DeviceError::kInitFailed)) {
    const HDerror code = hd_error_.load(std::memory_order_acquire);
    Close();
    error_.store(DeviceError::kInitFailed, std::memory_order_release);
    hd_error_.store(code, std::memory_order_release);
    return false;
  }
  error_.store(DeviceError::kNone, std::memory_order_release);
  exit_stop_.store(false, std::memory_order_release);
  if (exit_slot_ < 0) {
    exit_slot_ = RegisterForceStop([](void* self) { static_cast<OpenHapticsDevice*>(self)->StopForExit(); }, this);
  }
  schedule_ = api_->hdScheduleAsynchronous(&OpenHapticsDevice::Callback, this, hd::kMaxSchedulerPriority);
  api_->hdStartScheduler();
  scheduler_running_ = true;
  if (!CheckHdError(DeviceError::kSchedulerFailed)) {
    const HDerror code = hd_error_.load(std::memory_order_acquire);
    Close();
    error_.store(DeviceError::kSchedulerFailed, std::memory_order_release);
    hd_error_.store(code, std::memory_order_release);
    return false;
  }
  return true;
}

void OpenHapticsDevice::StopForExit() {
  exit_stop_.store(true, std::memory_order_release);
  // Two frames of the scheduler: the zero force has been set (or the scheduler does not run).
  const std::uint64_t f0 = frames_.load(std::memory_order_acquire);
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(20);
  while (frames_.load(std::memory_order_acquire) < f0 + 2 && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

void OpenHapticsDevice::Close() {
  if (exit_slot_ >= 0) {
    UnregisterForceStop(exit_slot_);
    exit_slot_ = -1;
  }
  link_.DropHook();
  if (api_ != nullptr) {
    // The callback sends zero from here on.
    DeviceError current = error_.load(std::memory_order_acquire);
    if (current == DeviceError::kNone) error_.store(DeviceError::kNotOpen, std::memory_order_release);
    if (scheduler_running_) {
      api_->hdStopScheduler();
      api_->hdUnschedule(schedule_);
      scheduler_running_ = false;
    }
    if (handle_ != hd::kInvalidHandle && api_->hdDisableDevice != nullptr) {
      api_->hdDisableDevice(handle_);
    }
  }
  handle_ = hd::kInvalidHandle;
  error_.store(DeviceError::kNotOpen, std::memory_order_release);
}

void OpenHapticsDevice::Unload() {
  Close();
  delete api_;
  api_ = nullptr;
  if (library_ != nullptr) {
    dlclose(library_);
    library_ = nullptr;
  }
}

HDCallbackCode OpenHapticsDevice::Callback(void* self) { return static_cast<OpenHapticsDevice*>(self)->Frame(); }

HDCallbackCode OpenHapticsDevice::Frame() {
  api_->hdBeginFrame(handle_);
  double p_mm[3] = {0, 0, 0};
  double v_mm[3] = {0, 0, 0};  // HD_CURRENT_VELOCITY: read, but the estimate below is used
  HDint buttons = 0;
  api_->hdGetDoublev(hd::kCurrentPosition, p_mm);
  api_->hdGetDoublev(hd::kCurrentVelocity, v_mm);
  api_->hdGetIntegerv(hd::kCurrentButtons, &buttons);
  double temps[kMaxMotors] = {};
  api_->hdGetDoublev(hd::kMotorTemperature, temps);
  double hottest = 0.0;
  for (int i = 0; i < motors_; ++i) hottest = std::isfinite(temps[i]) ? std::max(hottest, temps[i]) : 1.0;
  motor_temperature_.store(hottest, std::memory_order_release);
  if (hottest > kWarmOn) {
    motors_warm_.store(true, std::memory_order_release);
  } else if (hottest < kWarmOff && !forces_paused_.load(std::memory_order_relaxed)) {
    motors_warm_.store(false, std::memory_order_release);
  }
  const Eigen::Vector3d p(p_mm[0] * kMmToM, p_mm[1] * kMmToM, p_mm[2] * kMmToM);
  DeviceState s;
  if (p.allFinite()) {
    // Finite differences through a first-order low-pass: alpha = 1 - exp(-2 pi fc / rate).
    const double rate = params_.nominal_rate_hz;
    const double alpha = 1.0 - std::exp(-2.0 * std::numbers::pi * params_.velocity_cutoff_hz / rate);
    if (have_prev_) {
      const Eigen::Vector3d v_raw = (p - p_prev_) * rate;
      v_filtered_ += alpha * (v_raw - v_filtered_);
    } else {
      v_filtered_.setZero();
      have_prev_ = true;
    }
    p_prev_ = p;
    s.p_D = p;
    s.v_D = v_filtered_;
    s.buttons = static_cast<std::uint32_t>(buttons);
    link_.Publish(s);
  }

  const bool hooked = error_.load(std::memory_order_acquire) == DeviceError::kNone && p.allFinite() && link_.RunHook(s);
  link_.TakeForce(hooked, &force_cmd_);
  Eigen::Vector3d f = force_cmd_;
  const bool cut = error_.load(std::memory_order_acquire) != DeviceError::kNone || !f.allFinite() ||
                   exit_stop_.load(std::memory_order_acquire);
  if (cut) f.setZero();  // a fault or a non-finite force: zero at once (safety first)
  const double n = f.norm();
  if (n > info_.max_peak_force) f *= info_.max_peak_force / n;
  const double per_frame = params_.pause_fall_rate > 0.0 && std::isfinite(params_.pause_fall_rate)
                               ? params_.pause_fall_rate / params_.nominal_rate_hz
                               : OpenHapticsParams{}.pause_fall_rate / 1000.0;
  double cap = info_.max_peak_force;
  if (forces_paused_.load(std::memory_order_acquire)) {
    // A force error: ramp down from what the previous frame sent, never a step (and never back up).
    cap = std::max(0.0, last_sent_.norm() - per_frame);
    if (const double m = f.norm(); m > cap) f = m > 0.0 ? Eigen::Vector3d(f * (cap / m)) : Eigen::Vector3d::Zero();
  } else if (motors_warm_.load(std::memory_order_relaxed)) {
    // Warm motors (PreventWarmMotors): the clamp falls from what was sent to the continuous force and stays
    // there until the motors have cooled.
    cap = std::max(info_.max_continuous_force, last_sent_.norm() - per_frame);
    if (const double m = f.norm(); m > cap) f *= cap / m;
  }
  // Two clocks (the servo loop's ticks, these frames): the loop's fall limit holds per tick, this one per
  // frame, whatever number of ticks fell between two frames; on direction, as the loop's.
  if (!cut) f = HoldFallWithin(f, last_sent_, per_frame, cap);
  last_sent_ = f;
  api_->hdSetDoublev(hd::kCurrentForce, f.data());
  api_->hdEndFrame(handle_);

  const HDErrorInfo e = api_->hdGetError();
  frames_.fetch_add(1, std::memory_order_acq_rel);
  if (e.errorCode == hd::kSuccess) {
    if (forces_paused_.load(std::memory_order_relaxed) &&
        ++frames_since_force_error_ >= params_.force_error_clear_frames) {
      forces_paused_.store(false, std::memory_order_release);  // the condition cleared: the loop ramps back in
    }
  } else if (IsForceError(e.errorCode)) {
    hd_error_.store(e.errorCode, std::memory_order_release);
    if (e.errorCode == hd::kWarmMotors) motors_warm_.store(true, std::memory_order_release);
    frames_since_force_error_ = 0;
    if (!forces_paused_.exchange(true, std::memory_order_acq_rel)) {
      force_pauses_.fetch_add(1, std::memory_order_acq_rel);
    }
  } else {
    Fail(Classify(e.errorCode), e.errorCode);
    if (IsSchedulerError(e.errorCode)) return hd::kCallbackDone;
  }
  return hd::kCallbackContinue;
}

bool OpenHapticsDevice::Read(DeviceState* state) {
  if (error() != DeviceError::kNone) return false;
  if (link_.ReadInFrame(state)) return true;
  // TripleBuffer::Read copies its front slot even when nothing is new: only a fresh frame replaces
  // last_state_ (which Open() resets to rest, so that a reconnect reads nothing from before it).
  DeviceState fresh;
  const std::uint64_t now = NowNs();
  if (link_.ReadNewest(&fresh)) {
    last_state_ = fresh;
    last_state_.fresh = true;
    last_fresh_ns_ = now;
  } else {
    if (last_fresh_ns_ == 0) last_fresh_ns_ = now;  // the gap counts from the first read after Open()
    if (static_cast<double>(now - last_fresh_ns_) * 1e-9 > params_.gap_timeout) {
      Fail(DeviceError::kCommError, hd::kSuccess);
      return false;
    }
    last_state_.fresh = false;
  }
  *state = last_state_;
  return true;
}

}  // namespace kinhaptics::haptics
