// A stand-in for OpenHaptics' libHD.so (tests only): exports the HDAPI symbols kinhaptics calls, simulates
// a stylus (a point mass held by a hand spring toward a target, pushed by the forces it is sent), records
// every call and force, and fails on request (init failure, injected error codes, a dropped device) through
// the fakehd_* control functions or FAKEHD_FAIL_INIT=1.
//
// For a whole program (the GUI's stylus test), FAKEHD_HAND_PATH scripts the hand without control calls:
// keyframes "T X Y Z B, T X Y Z B, ..." (T [s] from the first frame, strictly increasing; X Y Z [mm]; B the
// buttons bit mask). The hand target moves linearly between keyframes and rests on the last; the buttons are
// the last keyframe's at or before T. The stylus sits on the target (no hand spring). FAKEHD_DROP_AT=N drops
// the device (a communication error on every frame) from frame N on.

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "fake_hd_control.h"
#include "kinhaptics/haptics/hd_api.h"

namespace hd = kinhaptics::haptics::hd;

namespace {

constexpr HHD kHandle = 1;
constexpr double kPeak = 3.3;         // Touch-like nominal max force [N]
constexpr double kContinuous = 0.88;  // [N]
constexpr double kStiffness = 1.26;   // [N/mm]
constexpr double kMass = 0.05;        // stylus mass [kg]
constexpr double kDamping = 1.0;      // hand damping [N*s/m]
constexpr double kDt = 1e-3;          // fake servo tick [s]
constexpr int kMotors = 3;            // HD_OUTPUT_DOF of a Touch
// Motor temperature, as HD_MOTOR_TEMPERATURE reports it: normalised between room temperature (0) and the
// overheat temperature (1) (the vendor's PreventWarmMotors example). The vendor documents no thermal model;
// assumed here: first order, T' = (T_ss - T) / kThermalTau with T_ss = kContinuousTemp (|f| / continuous)^2
// (the continuous force can be kept up without overheating, as the vendor says), and HD_WARM_MOTORS reported
// every frame while T >= 1. An injected HD_WARM_MOTORS heats the motors to the overheat temperature.
constexpr double kThermalTau = 2.0;      // [s]
constexpr double kContinuousTemp = 0.6;  // [-]

struct State {
  std::mutex mu;
  bool fail_init = false;
  bool manual = false;
  bool initialized = false;
  bool force_enabled = false;
  bool in_frame = false;
  std::vector<std::string> calls;
  std::deque<HDerror> errors;
  long frames = 0;
  long error_at = -1;
  HDerror error_code = 0;
  long errors_from = -1, errors_to = -1;  // a held error class
  HDerror errors_code = 0;
  long gap_at = -1;
  int gap_ms = 0;
  int done_returns = 0;      // the callback returned HD_CALLBACK_DONE
  int calls_after_done = 0;  // HDAPI calls after it other than the shutdown
  long drop_at = -1;
  bool drop_silent = false;
  bool dropped = false;
  int last_priority = -1;
  HDSchedulerCallback callback = nullptr;
  void* user = nullptr;
  std::vector<std::array<double, 3>> forces;
  double max_norm = 0;
  long nonfinite = 0;
  long over_limit = 0;
  long protocol_errors = 0;
  double hand[3] = {0, 0, 0};     // [mm]
  double hand_k = 0;              // [N/m]; 0: the stylus sits on the target
  double p[3] = {0, 0, 0};        // [mm]
  double v[3] = {0, 0, 0};        // [mm/s]
  double applied[3] = {0, 0, 0};  // [N] the force in effect
  double temperature = 0;         // normalised motor temperature [-], all motors alike
  int buttons = 0;
  struct Key {
    double t, x, y, z;
    int buttons;
  };
  std::vector<Key> path;  // FAKEHD_HAND_PATH, parsed at hdInitDevice
};

State& S() {
  static State s;
  return s;
}

std::atomic<bool> g_running{false};
std::thread g_thread;

void Log(State& s, const std::string& call) { s.calls.push_back(call); }

// Anything but the shutdown after the callback said HD_CALLBACK_DONE is a protocol breach.
void AfterDone(State& s) {
  if (s.done_returns > 0) ++s.calls_after_done;
}

// One scheduler tick: the callback, as the real scheduler would call it.
void RunOneFrame() {
  HDSchedulerCallback cb;
  void* user;
  {
    State& s = S();
    std::lock_guard<std::mutex> lock(s.mu);
    if (s.dropped && s.drop_silent) return;
    if (s.done_returns > 0) return;  // the scheduler no longer calls a callback that returned DONE
    cb = s.callback;
    user = s.user;
  }
  if (cb == nullptr) return;
  const HDCallbackCode code = cb(user);
  if (code == hd::kCallbackDone) {
    State& s = S();
    std::lock_guard<std::mutex> lock(s.mu);
    ++s.done_returns;
  }
}

void SchedulerThread() {
  auto next = std::chrono::steady_clock::now();
  while (g_running.load()) {
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
    int gap = 0;
    {
      State& s = S();
      std::lock_guard<std::mutex> lock(s.mu);
      if (s.gap_at >= 0 && s.frames >= s.gap_at) {
        gap = s.gap_ms;
        s.gap_at = -1;
      }
    }
    if (gap > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(gap));
      next = std::chrono::steady_clock::now();
    }
    RunOneFrame();
  }
}

// Parses FAKEHD_HAND_PATH; an unparsable one is a test bug: said on stderr, and the path is left empty.
std::vector<State::Key> ParsePath(const char* text) {
  std::vector<State::Key> keys;
  const std::string all(text);
  std::size_t pos = 0;
  while (pos < all.size()) {
    const std::size_t end = std::min(all.find(',', pos), all.size());
    const std::string item = all.substr(pos, end - pos);
    pos = end + 1;
    if (item.find_first_not_of(" \t") == std::string::npos) continue;
    State::Key k{};
    if (std::sscanf(item.c_str(), "%lf %lf %lf %lf %d", &k.t, &k.x, &k.y, &k.z, &k.buttons) != 5 ||
        (!keys.empty() && !(k.t > keys.back().t))) {
      std::fprintf(stderr, "fake_hd: FAKEHD_HAND_PATH: bad keyframe '%s'\n", item.c_str());
      return {};
    }
    keys.push_back(k);
  }
  return keys;
}

// Puts the hand on the scripted path at time t [s].
void FollowPath(State& s, double t) {
  const auto& k = s.path;
  std::size_t i = 0;
  while (i + 1 < k.size() && k[i + 1].t <= t) ++i;
  s.buttons = k[i].buttons;
  double a = 0.0;
  if (i + 1 < k.size() && t > k[i].t) a = (t - k[i].t) / (k[i + 1].t - k[i].t);
  const State::Key& b = i + 1 < k.size() ? k[i + 1] : k[i];
  s.hand[0] = k[i].x + a * (b.x - k[i].x);
  s.hand[1] = k[i].y + a * (b.y - k[i].y);
  s.hand[2] = k[i].z + a * (b.z - k[i].z);
}

void Integrate(State& s) {
  for (int i = 0; i < 3; ++i) {
    if (s.hand_k <= 0) {
      s.p[i] = s.hand[i];
      s.v[i] = 0;
      continue;
    }
    const double x = s.p[i] * 1e-3, v = s.v[i] * 1e-3, h = s.hand[i] * 1e-3;
    const double f = s.hand_k * (h - x) - kDamping * v + s.applied[i];
    const double v_new = v + kDt * f / kMass;
    s.v[i] = v_new * 1e3;
    s.p[i] = (x + kDt * v_new) * 1e3;
  }
}

}  // namespace

extern "C" {

__attribute__((visibility("default"))) HHD hdInitDevice(HDstring config) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  Log(s, config == nullptr ? "hdInitDevice(default)" : "hdInitDevice(named)");
  const char* env = std::getenv("FAKEHD_FAIL_INIT");
  if (s.fail_init || (env != nullptr && std::strcmp(env, "1") == 0)) {
    s.errors.push_back(hd::kDeviceFault);
    return hd::kInvalidHandle;
  }
  s.initialized = true;
  s.done_returns = 0;  // a new session schedules a new callback
  // A device that dropped and is initialized again has been plugged back in.
  if (s.dropped) {
    s.dropped = false;
    s.drop_at = -1;
  }
  static bool environment_read = false;  // the environment scripts the first session only
  if (!environment_read) {
    environment_read = true;
    if (const char* drop = std::getenv("FAKEHD_DROP_AT"); drop != nullptr) s.drop_at = std::atol(drop);
    // FAKEHD_ERRORS="CODE FROM TO": hdGetError reports CODE (hex or decimal) every frame in [FROM, TO].
    if (const char* errs = std::getenv("FAKEHD_ERRORS"); errs != nullptr) {
      unsigned code = 0;
      long from = -1, to = -1;
      if (std::sscanf(errs, "%i %ld %ld", reinterpret_cast<int*>(&code), &from, &to) == 3) {
        s.errors_code = code;
        s.errors_from = from;
        s.errors_to = to;
      } else {
        std::fprintf(stderr, "fake_hd: FAKEHD_ERRORS: expected 'CODE FROM TO', got '%s'\n", errs);
      }
    }
    if (const char* path = std::getenv("FAKEHD_HAND_PATH"); path != nullptr) {
      s.path = ParsePath(path);
      s.hand_k = 0;
    }
  }
  return kHandle;
}

__attribute__((visibility("default"))) void hdDisableDevice(HHD) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  Log(s, "hdDisableDevice");
  s.initialized = false;
  s.force_enabled = false;
}

__attribute__((visibility("default"))) void hdMakeCurrentDevice(HHD h) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  Log(s, "hdMakeCurrentDevice");
  AfterDone(s);
  if (h != kHandle) ++s.protocol_errors;
}

__attribute__((visibility("default"))) void hdEnable(HDenum cap) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  Log(s, cap == hd::kForceOutput ? "hdEnable(HD_FORCE_OUTPUT)" : "hdEnable(other)");
  AfterDone(s);
  if (cap == hd::kForceOutput) s.force_enabled = true;
}

__attribute__((visibility("default"))) void hdDisable(HDenum) {}

__attribute__((visibility("default"))) HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback cb, void* user,
                                                                                HDushort priority) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  Log(s, "hdScheduleAsynchronous");
  s.callback = cb;
  s.user = user;
  s.last_priority = priority;
  return 7;
}

__attribute__((visibility("default"))) void hdUnschedule(HDSchedulerHandle) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  Log(s, "hdUnschedule");
  s.callback = nullptr;
  s.user = nullptr;
}

__attribute__((visibility("default"))) void hdStartScheduler(void) {
  bool manual;
  {
    State& s = S();
    std::lock_guard<std::mutex> lock(s.mu);
    Log(s, "hdStartScheduler");
    if (!s.initialized) ++s.protocol_errors;
    manual = s.manual;
  }
  if (!manual && !g_running.exchange(true)) g_thread = std::thread(SchedulerThread);
}

__attribute__((visibility("default"))) void hdStopScheduler(void) {
  {
    State& s = S();
    std::lock_guard<std::mutex> lock(s.mu);
    Log(s, "hdStopScheduler");
  }
  if (g_running.exchange(false) && g_thread.joinable()) g_thread.join();
}

__attribute__((visibility("default"))) void hdBeginFrame(HHD h) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  AfterDone(s);
  if (s.in_frame || h != kHandle || !s.initialized) ++s.protocol_errors;
  s.in_frame = true;
  if (!s.path.empty()) FollowPath(s, static_cast<double>(s.frames) * kDt);
  Integrate(s);
}

__attribute__((visibility("default"))) void hdEndFrame(HHD h) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  AfterDone(s);
  if (!s.in_frame || h != kHandle) ++s.protocol_errors;
  s.in_frame = false;
  ++s.frames;
  if (s.frames == s.error_at) s.errors.push_back(s.error_code);
  if (s.frames >= s.errors_from && s.frames <= s.errors_to) s.errors.push_back(s.errors_code);
  const double f2 = s.applied[0] * s.applied[0] + s.applied[1] * s.applied[1] + s.applied[2] * s.applied[2];
  s.temperature += kDt / kThermalTau * (kContinuousTemp * f2 / (kContinuous * kContinuous) - s.temperature);
  for (const HDerror e : s.errors) {
    if (e == hd::kWarmMotors) s.temperature = std::max(s.temperature, 1.0);
  }
  if (s.temperature >= 1.0 && std::find(s.errors.begin(), s.errors.end(), hd::kWarmMotors) == s.errors.end()) {
    s.errors.push_back(hd::kWarmMotors);
  }
  if (s.drop_at >= 0 && s.frames >= s.drop_at) s.dropped = true;
  if (s.dropped && !s.drop_silent) s.errors.push_back(hd::kCommError);
}

__attribute__((visibility("default"))) void hdGetDoublev(HDenum pname, HDdouble* out) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  AfterDone(s);
  switch (pname) {
    case hd::kCurrentPosition:
      if (!s.in_frame) ++s.protocol_errors;
      for (int i = 0; i < 3; ++i) out[i] = s.p[i];
      break;
    case hd::kCurrentVelocity:
      if (!s.in_frame) ++s.protocol_errors;
      for (int i = 0; i < 3; ++i) out[i] = s.v[i];
      break;
    case hd::kNominalMaxForce:
      out[0] = kPeak;
      break;
    case hd::kNominalMaxContinuousForce:
      out[0] = kContinuous;
      break;
    case hd::kNominalMaxStiffness:
      out[0] = kStiffness;
      break;
    case hd::kMotorTemperature:
      for (int i = 0; i < kMotors; ++i) out[i] = s.temperature;
      break;
    case hd::kUsableWorkspaceDimensions: {
      const double ws[6] = {-80, -50, -35, 80, 70, 35};  // [mm]; like a Touch's, not centred on D's origin
      for (int i = 0; i < 6; ++i) out[i] = ws[i];
      break;
    }
    default:
      s.errors.push_back(0x0100);  // HD_INVALID_ENUM
  }
}

__attribute__((visibility("default"))) void hdGetIntegerv(HDenum pname, HDint* out) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  AfterDone(s);
  if (pname == hd::kCurrentButtons) {
    if (!s.in_frame) ++s.protocol_errors;
    out[0] = s.buttons;
  } else if (pname == hd::kOutputDof) {
    out[0] = kMotors;
  } else {
    s.errors.push_back(0x0100);
  }
}

__attribute__((visibility("default"))) void hdSetDoublev(HDenum pname, const HDdouble* in) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  AfterDone(s);
  if (pname != hd::kCurrentForce) {
    s.errors.push_back(0x0100);
    return;
  }
  if (!s.in_frame || !s.force_enabled) ++s.protocol_errors;
  s.forces.push_back({in[0], in[1], in[2]});
  const bool finite = std::isfinite(in[0]) && std::isfinite(in[1]) && std::isfinite(in[2]);
  if (!finite) {
    ++s.nonfinite;
    return;
  }
  const double n = std::sqrt(in[0] * in[0] + in[1] * in[1] + in[2] * in[2]);
  if (n > s.max_norm) s.max_norm = n;
  if (n > kPeak + 1e-9) {
    ++s.over_limit;
    s.errors.push_back(hd::kExceededMaxForce);  // the real device refuses and reports
    return;
  }
  for (int i = 0; i < 3; ++i) s.applied[i] = in[i];
}

__attribute__((visibility("default"))) HDErrorInfo hdGetError(void) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  AfterDone(s);
  HDErrorInfo e{hd::kSuccess, 0, kHandle};
  if (!s.errors.empty()) {
    e.errorCode = s.errors.front();
    s.errors.pop_front();
  }
  return e;
}

// Control functions.
__attribute__((visibility("default"))) void fakehd_reset(void) {
  if (g_running.exchange(false) && g_thread.joinable()) g_thread.join();
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  s.fail_init = s.manual = s.initialized = s.force_enabled = s.in_frame = false;
  s.calls.clear();
  s.errors.clear();
  s.frames = 0;
  s.error_at = -1;
  s.error_code = 0;
  s.errors_from = s.errors_to = -1;
  s.errors_code = 0;
  s.gap_at = -1;
  s.gap_ms = 0;
  s.done_returns = s.calls_after_done = 0;
  s.drop_at = -1;
  s.drop_silent = s.dropped = false;
  s.last_priority = -1;
  s.callback = nullptr;
  s.user = nullptr;
  s.forces.clear();
  s.max_norm = 0;
  s.nonfinite = s.over_limit = s.protocol_errors = 0;
  for (int i = 0; i < 3; ++i) s.hand[i] = s.p[i] = s.v[i] = s.applied[i] = 0;
  s.hand_k = 0;
  s.buttons = 0;
  s.temperature = 0;
  s.path.clear();
}
__attribute__((visibility("default"))) void fakehd_set_motor_temperature(double t) {
  std::lock_guard<std::mutex> lock(S().mu);
  S().temperature = t;
}
__attribute__((visibility("default"))) double fakehd_motor_temperature(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().temperature;
}
__attribute__((visibility("default"))) void fakehd_set_fail_init(int fail) {
  std::lock_guard<std::mutex> lock(S().mu);
  S().fail_init = fail != 0;
}
__attribute__((visibility("default"))) void fakehd_set_manual(int manual) {
  std::lock_guard<std::mutex> lock(S().mu);
  S().manual = manual != 0;
}
__attribute__((visibility("default"))) void fakehd_run_frames(int n) {
  for (int i = 0; i < n; ++i) RunOneFrame();
}
__attribute__((visibility("default"))) void fakehd_set_hand(double x, double y, double z, double k) {
  State& s = S();
  std::lock_guard<std::mutex> lock(s.mu);
  s.hand[0] = x;
  s.hand[1] = y;
  s.hand[2] = z;
  s.hand_k = k;
  if (k <= 0) {
    for (int i = 0; i < 3; ++i) s.p[i] = s.hand[i];
  }
}
__attribute__((visibility("default"))) void fakehd_set_buttons(int b) {
  std::lock_guard<std::mutex> lock(S().mu);
  S().buttons = b;
}
__attribute__((visibility("default"))) void fakehd_inject_error(unsigned code, long at_frame) {
  std::lock_guard<std::mutex> lock(S().mu);
  S().error_code = code;
  S().error_at = at_frame;
}
__attribute__((visibility("default"))) void fakehd_drop(long at_frame, int silent) {
  std::lock_guard<std::mutex> lock(S().mu);
  S().drop_at = at_frame;
  S().drop_silent = silent != 0;
}
__attribute__((visibility("default"))) long fakehd_frames(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().frames;
}
__attribute__((visibility("default"))) long fakehd_force_count(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return static_cast<long>(S().forces.size());
}
__attribute__((visibility("default"))) void fakehd_force(long i, double out[3]) {
  std::lock_guard<std::mutex> lock(S().mu);
  const auto& f = S().forces.at(static_cast<std::size_t>(i));
  for (int k = 0; k < 3; ++k) out[k] = f[k];
}
__attribute__((visibility("default"))) double fakehd_max_force_norm(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().max_norm;
}
__attribute__((visibility("default"))) long fakehd_nonfinite_forces(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().nonfinite;
}
__attribute__((visibility("default"))) long fakehd_over_limit_forces(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().over_limit;
}
__attribute__((visibility("default"))) long fakehd_protocol_errors(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().protocol_errors;
}
__attribute__((visibility("default"))) int fakehd_call_index(const char* name) {
  std::lock_guard<std::mutex> lock(S().mu);
  const auto& c = S().calls;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i] == name) return static_cast<int>(i);
  }
  return -1;
}
__attribute__((visibility("default"))) int fakehd_call_count(const char* name) {
  std::lock_guard<std::mutex> lock(S().mu);
  int n = 0;
  for (const auto& c : S().calls) n += c == name ? 1 : 0;
  return n;
}
__attribute__((visibility("default"))) int fakehd_last_priority(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().last_priority;
}
__attribute__((visibility("default"))) void fakehd_inject_errors(unsigned code, long from_frame, long to_frame) {
  std::lock_guard<std::mutex> lock(S().mu);
  S().errors_code = code;
  S().errors_from = from_frame;
  S().errors_to = to_frame;
}
__attribute__((visibility("default"))) void fakehd_gap(long at_frame, int ms) {
  std::lock_guard<std::mutex> lock(S().mu);
  S().gap_at = at_frame;
  S().gap_ms = ms;
}
__attribute__((visibility("default"))) int fakehd_done_returns(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().done_returns;
}
__attribute__((visibility("default"))) int fakehd_calls_after_done(void) {
  std::lock_guard<std::mutex> lock(S().mu);
  return S().calls_after_done;
}
__attribute__((visibility("default"))) void fakehd_position(double out_mm[3]) {
  std::lock_guard<std::mutex> lock(S().mu);
  for (int i = 0; i < 3; ++i) out_mm[i] = S().p[i];
}

}  // extern "C"
