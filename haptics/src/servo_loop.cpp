#include "kinhaptics/haptics/servo_loop.h"

#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include "clock.h"

namespace kinhaptics::haptics {
namespace {

using internal::NowNs;
using internal::ToTimespec;

// The slot of d: the stylus and the Haply share the force-device slot.
int Index(DeviceKind d) { return static_cast<int>(IsForceDevice(d) ? DeviceKind::kStylus : d); }

// The real-time window: the factor and the behind flag are taken over this much wall time [ns].
constexpr std::uint64_t kRealTimeWindowNs = 250000000;

}  // namespace

int SubstepsPerWake(double dt) {
  if (!(dt > 0.0) || dt >= 1.0 / kMaxWakeRate) return 1;
  // ceil, less a hair so that 1 ms / 1e-5 s (100.00000000000001 in doubles) is 100.
  return static_cast<int>(std::ceil(1.0 / (kMaxWakeRate * dt) - 1e-9));
}

std::string_view ToString(Notice n) {
  switch (n) {
    case Notice::kNone:
      return "none";
    case Notice::kDeviceError:
      return "device error";
    case Notice::kDeadlineMisses:
      return "deadline misses";
    case Notice::kDeviceNotReady:
      return "device not ready";
    case Notice::kParamsRejected:
      return "params rejected";
    case Notice::kModeRejected:
      return "mode rejected";
    case Notice::kNonFinite:
      return "non-finite force";
    case Notice::kForcesPaused:
      return "forces paused";
    case Notice::kForcesResumed:
      return "forces resumed";
  }
  return "unknown";
}

Command Command::SetMode(const engine::Mode& m) {
  Command c;
  c.kind = CommandKind::kSetMode;
  c.mode = m;
  return c;
}
Command Command::SetParams(const engine::SimulationParams& p) {
  Command c;
  c.kind = CommandKind::kSetParams;
  c.params = p;
  return c;
}
Command Command::SelectDevice(DeviceKind d) {
  Command c;
  c.kind = CommandKind::kSelectDevice;
  c.device = d;
  return c;
}
Command Command::SetForceFeedback(bool on) {
  Command c;
  c.kind = CommandKind::kSetForceFeedback;
  c.flag = on;
  return c;
}
Command Command::Reset(const Eigen::Vector2d& p_WE, const engine::Mode& m) {
  Command c;
  c.kind = CommandKind::kReset;
  c.point = p_WE;
  c.mode = m;
  return c;
}
Command Command::ResetJoints(const Eigen::Vector2d& q, int assembly_mode) {
  Command c;
  c.kind = CommandKind::kResetJoints;
  c.point = q;
  c.assembly = assembly_mode;
  return c;
}
Command Command::SetMapping(DeviceKind d, const WorkspaceMapping& m) {
  Command c;
  c.kind = CommandKind::kSetMapping;
  c.device = d;
  c.mapping = m;
  return c;
}
Command Command::ResetStats() { return Command{}; }
Command Command::SetCompare(bool on) {
  Command c;
  c.kind = CommandKind::kSetCompare;
  c.flag = on;
  return c;
}

ServoLoop::ServoLoop(const ServoLoopConfig& config, const ServoDevices& devices)
    : config_(config),
      devices_(devices),
      safety_(config.safety, config.period, 0.0, 0.0),
      active_(DeviceKind::kMouse),
      device_(devices.mouse),
      force_feedback_(config.force_feedback),
      mappings_{config.mouse_mapping, config.scripted_mapping, config.stylus_mapping},
      period_hist_(std::make_unique<DurationHistogram>()),
      jitter_hist_(std::make_unique<DurationHistogram>()),
      tick_hist_(std::make_unique<DurationHistogram>()),
      commands_(std::make_unique<SpscQueue<Command, 64>>()) {
  if (devices.mouse == nullptr) throw std::invalid_argument("servo_loop.devices.mouse must be set, got null");
  if (!(std::abs(config.period - config.sim.dt) <= 1e-12)) {
    throw std::invalid_argument("servo_loop.period must equal sim.dt (" + std::to_string(config.sim.dt) + " s), got " +
                                std::to_string(config.period));
  }
  if (config.max_consecutive_overruns < 1) {
    throw std::invalid_argument("servo_loop.max_consecutive_overruns must be >= 1, got " +
                                std::to_string(config.max_consecutive_overruns));
  }
  if (!(config.wake_budget > 0.0 && config.wake_budget < 1.0)) {
    throw std::invalid_argument("servo_loop.wake_budget must be in (0, 1), got " + std::to_string(config.wake_budget));
  }
  if (config.stats_interval_ticks < 3) {
    throw std::invalid_argument("servo_loop.stats_interval_ticks must be >= 3, got " +
                                std::to_string(config.stats_interval_ticks));
  }
  substeps_ = SubstepsPerWake(config.period);
  wake_ns_ = static_cast<std::uint64_t>(substeps_) * static_cast<std::uint64_t>(std::llround(config.period * 1e9));
  snap_.stats.substeps_per_wake = substeps_;
  sim_ = config.start_p_WE ? std::make_unique<engine::Simulation>(config.sim, config.start_mode, *config.start_p_WE)
                           : std::make_unique<engine::Simulation>(config.sim, config.start_mode);
  snap_.step = sim_->state();
  snap_.params = sim_->params();
  snap_.force_feedback = force_feedback_;
  snapshots_ = std::make_unique<TripleBuffer<Snapshot>>(snap_);
  if (config.tick_trace) trace_ = std::make_unique<SpscQueue<TickSample, 4096>>();
  devices_.mouse->SnapToCursor();
  safety_.SetEnvelope(EnvelopeOf(devices_.mouse->info(), config_.safety.peak_time));
  Refit();
  if (config.start_device != DeviceKind::kMouse) {
    SelectDevice(config.start_device, Notice::kDeviceNotReady, "start device not ready: using the mouse");
  }
  snap_.device = active_;
}

ServoLoop::~ServoLoop() {
  Stop();
  device_->WriteForce(Eigen::Vector3d::Zero());
}

bool ServoLoop::Send(const Command& c) {
  if (commands_->Push(c)) return true;
  commands_dropped_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool ServoLoop::ReadSnapshot(Snapshot* out) { return snapshots_->Read(out); }

bool ServoLoop::ReadTickSample(TickSample* out) { return trace_ != nullptr && trace_->Pop(out); }

void ServoLoop::PushTickSample() {
  TickSample t;
  t.tick = snap_.tick;
  t.time = snap_.step.time;
  t.p_WE = snap_.step.p_WE;
  t.definer = snap_.step.definer;
  t.engaged = snap_.engaged;
  t.f_D_command = snap_.f_D_command;
  t.f_D_sent = snap_.f_D_sent;
  t.c_rendered = snap_.friction_fit.c_rendered;
  t.obstacle_contact = snap_.step.obstacle_contact;
  t.obstacle_penetration = snap_.step.obstacle_penetration;
  t.device = snap_.device;
  t.force_feedback = snap_.force_feedback;
  t.compare = snap_.compare;
  if (snap_.compare) {
    t.ghost_p_WE = snap_.ghost.p_WE;
    t.ghost_definer = snap_.ghost.definer;
    t.ghost_force = snap_.ghost.ForceOnProxy().norm();
  }
  if (!trace_->Push(t)) ++snap_.stats.trace_dropped;
}

Device* ServoLoop::DeviceFor(DeviceKind d) const {
  switch (d) {
    case DeviceKind::kMouse:
      return devices_.mouse;
    case DeviceKind::kScripted:
      return devices_.scripted;
    case DeviceKind::kStylus:
    case DeviceKind::kHaply:
      return devices_.stylus;
  }
  return nullptr;
}

const WorkspaceMapping& ServoLoop::MappingFor(DeviceKind d) const { return mappings_[Index(d)]; }

void ServoLoop::Post(Notice n, const char* message) {
  snap_.notice = n;
  ++snap_.notice_count;
  std::snprintf(snap_.message, sizeof(snap_.message), "%s", message);
}

void ServoLoop::SelectDevice(DeviceKind d, Notice why, const char* message) {
  Device* next = DeviceFor(d);
  if (next == nullptr || next->error() != DeviceError::kNone) {
    Post(why, message);
    return;
  }
  device_->WriteForce(Eigen::Vector3d::Zero());
  // The force-device slot is named after the device in it (so are snapshots, notices and results).
  active_ = IsForceDevice(d) && next->kind() == DeviceKind::kHaply ? DeviceKind::kHaply
            : IsForceDevice(d)                                     ? DeviceKind::kStylus
                                                                   : d;
  device_ = next;
  safety_.SetEnvelope(EnvelopeOf(device_->info(), config_.safety.peak_time));  // resets: the force ramps in
  Refit();
  stale_ticks_ = 0;
  forces_paused_ = false;
  if (d == DeviceKind::kMouse) devices_.mouse->SnapToCursor();
}

void ServoLoop::FallBackToMouse(Notice why, const char* format, ...) {
  char message[96];
  va_list args;
  va_start(args, format);
  std::vsnprintf(message, sizeof(message), format, args);
  va_end(args);
  device_->WriteForce(Eigen::Vector3d::Zero());
  SelectDevice(DeviceKind::kMouse, why, message);
  Post(why, message);
}

void ServoLoop::Refit() {
  fit_ = FitFrictionLaw(sim_->params().friction.c, safety_.envelope(), MappingFor(active_).force_scale);
  snap_.friction_fit = fit_;
}

void ServoLoop::ApplyCommands() {
  Command c;
  while (commands_->Pop(&c)) Apply(c);
}

void ServoLoop::Apply(const Command& c) {
  switch (c.kind) {
    case CommandKind::kSetMode:
      if (!sim_->SetMode(c.mode)) Post(Notice::kModeRejected, "mode change rejected: end-effector unreachable");
      ghost_.Sync(*sim_);
      // No re-engagement: the new mode keeps E where it was, so the coupler's stretch, and the force on the
      // hand, carry on unchanged (a reset waited for the force to fall below the engage threshold, which a
      // hand pushing into a stop never lets it do, and dropped the force to zero in one tick).
      break;
    case CommandKind::kSetParams: {
      rebuilt_this_tick_ = true;  // allowed to allocate (Bullet rebuild)
      ++snap_.stats.rebuild_ticks;
      if (const auto error = sim_->SetParams(c.params)) {
        Post(Notice::kParamsRejected, error->c_str());
      } else {
        snap_.params = sim_->params();
      }
      if (!ghost_.Follow(*sim_)) {
        Post(Notice::kParamsRejected, "compare off: the other behaviour does not accept these params");
      }
      snap_.compare = ghost_.enabled();
      Refit();
      safety_.Reset();
      break;
    }
    case CommandKind::kSelectDevice: {
      char message[96];
      std::snprintf(message, sizeof(message), "%s not ready: staying on %s", ToString(c.device).data(),
                    ToString(active_).data());
      SelectDevice(c.device, Notice::kDeviceNotReady, message);
      break;
    }
    case CommandKind::kSetForceFeedback:
      if (c.flag && !force_feedback_) safety_.Reset();
      force_feedback_ = c.flag;
      break;
    case CommandKind::kReset:
      if (!sim_->Reset(c.point, c.mode)) Post(Notice::kModeRejected, "reset rejected: point unreachable");
      ghost_.Sync(*sim_);
      // No re-engagement: the new mode keeps E where it was, so the coupler's stretch, and the force on the
      // hand, carry on unchanged (a reset waited for the force to fall below the engage threshold, which a
      // hand pushing into a stop never lets it do, and dropped the force to zero in one tick).
      break;
    case CommandKind::kResetJoints:
      if (!sim_->ResetJoints(c.point, c.assembly)) {
        Post(Notice::kModeRejected, "joint reset rejected: cannot assemble");
      }
      ghost_.Sync(*sim_);
      // No re-engagement: the new mode keeps E where it was, so the coupler's stretch, and the force on the
      // hand, carry on unchanged (a reset waited for the force to fall below the engage threshold, which a
      // hand pushing into a stop never lets it do, and dropped the force to zero in one tick).
      break;
    case CommandKind::kSetMapping:
      mappings_[Index(c.device)] = c.mapping;
      if (c.device == active_) {
        safety_.Reset();
        Refit();
      }
      break;
    case CommandKind::kSetCompare:
      rebuilt_this_tick_ = true;  // builds or frees the ghost's Simulation (allocates)
      ++snap_.stats.rebuild_ticks;
      if (!c.flag) {
        ghost_.Disable();
      } else if (!ghost_.Enable(*sim_)) {
        Post(Notice::kParamsRejected, "compare rejected: the other behaviour does not accept these params");
      }
      snap_.compare = ghost_.enabled();
      break;
    case CommandKind::kResetStats: {
      period_hist_->Clear();
      jitter_hist_->Clear();
      tick_hist_->Clear();
      const std::uint64_t rebuilds = snap_.stats.rebuild_ticks;
      const bool realtime = snap_.stats.realtime_priority;
      snap_.stats = LoopStats{};
      snap_.stats.rebuild_ticks = rebuilds;
      snap_.stats.realtime_priority = realtime;
      snap_.stats.substeps_per_wake = substeps_;
      rt_window_start_ns_ = 0;
      consecutive_overruns_ = 0;
      rate_window_ticks_ = 0;
      rate_window_start_ns_ = 0;
      break;
    }
  }
}

void ServoLoop::Tick() {
  StepOnce();
  Publish();
}

void ServoLoop::StepOnce() {
  const std::uint64_t t0 = NowNs();
  ApplyCommands();

  // Read; a failing force device gives way to the mouse.
  DeviceState s = dev_state_;
  bool ok = device_->Read(&s);
  if ((!ok || device_->error() != DeviceError::kNone) && active_ != DeviceKind::kMouse) {
    FallBackToMouse(Notice::kDeviceError, "%s: %s; zero force, switched to the mouse", ToString(active_).data(),
                    ToString(device_->error()).data());
    s = DeviceState{};
    ok = device_->Read(&s);
  }
  if (!s.p_D.allFinite() || !s.v_D.allFinite()) {
    ++snap_.stats.nonfinite;
    s = dev_state_;  // hold the last good reading, not engaged
    ok = false;
  }
  dev_state_ = s;
  // A gap in the device's frames is ridden out (the device fails it past its own bound); after it the force
  // ramps back in. A force error pauses the forces (the stylus stays) until it clears. The ticks of one wake
  // after its first share the wake's device frame: not a gap (they count as the frame's, for the fall limit).
  const bool new_frame = s.fresh || substep_ > 0;
  if (!s.fresh) {
    if (substep_ == 0) ++stale_ticks_;
  } else {
    if (stale_ticks_ >= config_.gap_ticks) safety_.Reramp();
    stale_ticks_ = 0;
  }
  const bool paused = device_->ForcesPaused();
  if (paused != forces_paused_) {
    forces_paused_ = paused;
    char message[128];
    std::snprintf(message, sizeof(message),
                  paused ? "%s: force error, forces paused until it clears (the stylus stays)"
                         : "%s: force error cleared, forces ramp back in",
                  ToString(active_).data());
    Post(paused ? Notice::kForcesPaused : Notice::kForcesResumed, message);
    if (!paused) safety_.Reramp();
  }

  const WorkspaceMapping& map = MappingFor(active_);
  engine::StepInput in;
  in.p_WProxy = DeviceToScene(map, s.p_D);
  in.v_WProxy = DeviceVelocityToScene(map, s.v_D);
  in.engaged = ok && (s.buttons & 1u) != 0;
  // The envelope, applied once: the engine limits the coupler and the friction to it (scene newtons).
  const bool force_held = in.engaged && !forces_paused_;  // paused: nothing on the hand, nothing on the linkage
  safety_.SetThermal(device_->MotorsWarm(), forces_paused_);
  const double allowance = safety_.Allowance(force_held);
  const double force_scale = map.force_scale > 0.0 && std::isfinite(map.force_scale) ? map.force_scale : 1.0;
  in.force_limit = allowance / force_scale;
  in.friction_scale = fit_.scale();
  const engine::StepOutput& out = sim_->Step(in);
  if (const engine::StepOutput* ghost = ghost_.Step(in)) snap_.ghost = *ghost;

  const Eigen::Vector3d f_cmd = SceneForceToDevice(map, out.f_intended_W, s.p_D, s.v_D);
  Eigen::Vector3d f_out = SceneForceToDevice(map, out.ForceOnProxy(), s.p_D, s.v_D);
  // The virtual plane gets what the in-plane force leaves of the allowance.
  const double z_room = std::sqrt(std::max(0.0, allowance * allowance - f_out.head<2>().squaredNorm()));
  f_out.z() = std::clamp(f_out.z(), -z_room, z_room);
  const std::uint64_t nonfinite_before = safety_.nonfinite_count();
  const double used = force_scale * (out.f_coupler_W.norm() + out.f_friction_W.norm());
  const Eigen::Vector3d f_safe = safety_.Admit(f_out, f_cmd, force_held, std::max(used, f_out.norm()), new_frame);
  if (safety_.nonfinite_count() != nonfinite_before) {
    ++snap_.stats.nonfinite;
    Post(Notice::kNonFinite, "non-finite force replaced by zero");
  }
  const Eigen::Vector3d f_sent = force_feedback_ ? f_safe : Eigen::Vector3d::Zero();
  device_->WriteForce(f_sent);

  const double c = fit_.c_rendered;
  const double ratio = c > 0.0 ? out.friction_magnitude / c : 0.0;
  if (active_ == DeviceKind::kMouse) devices_.mouse->SetFrictionRatio(force_feedback_ ? ratio : 0.0);

  // Snapshot.
  ++snap_.tick;
  snap_.step = out;
  snap_.p_WProxy = in.p_WProxy;
  snap_.v_WProxy = in.v_WProxy;
  snap_.engaged = in.engaged;
  snap_.p_D = s.p_D;
  snap_.f_D_command = f_cmd;
  snap_.f_D_sent = f_sent;
  snap_.f_D_fade = force_feedback_ ? safety_.last_fade() : Eigen::Vector3d::Zero();
  snap_.friction_ratio = ratio;
  snap_.force_limit = allowance;
  snap_.motors_warm = safety_.motors_warm();
  snap_.device = active_;
  snap_.device_error = device_->error();
  snap_.engage = safety_.state();
  snap_.force_feedback = force_feedback_;
  snap_.running_thread = running_.load(std::memory_order_relaxed);
  snap_.stats.ticks = snap_.tick;
  snap_.stats.saturated = safety_.saturated_count();
  snap_.stats.commands_dropped = commands_dropped_.load(std::memory_order_relaxed);
  const std::uint64_t t1 = NowNs();
  tick_hist_->Add(static_cast<double>(t1 - t0) * 1e-9);
  RefreshStats();
}

void ServoLoop::Publish() {
  if (trace_) PushTickSample();
  snapshots_->Write(snap_);
}

int ServoLoop::RunWake(std::uint64_t start_ns) {
  // The real-time window, from wake start to wake start: simulated time run over the wall time it took.
  if (rt_window_start_ns_ == 0) {
    rt_window_start_ns_ = start_ns;
    rt_window_run_ = rt_window_owed_ = 0;
  } else if (start_ns - rt_window_start_ns_ >= kRealTimeWindowNs) {
    snap_.stats.realtime_factor = static_cast<double>(rt_window_run_) * config_.period /
                                  (static_cast<double>(start_ns - rt_window_start_ns_) * 1e-9);
    snap_.stats.behind = 100 * (rt_window_owed_ - rt_window_run_) > rt_window_owed_;
    rt_window_start_ns_ = start_ns;
    rt_window_run_ = rt_window_owed_ = 0;
  }
  const auto budget_ns = static_cast<std::uint64_t>(config_.wake_budget * static_cast<double>(wake_ns_));
  int run = 0;
  bool rebuilt = false;
  for (substep_ = 0; substep_ < substeps_; ++substep_) {
    StepOnce();
    ++run;
    rebuilt = rebuilt || rebuilt_this_tick_;
    if (NowNs() - start_ns >= budget_ns) break;
  }
  substep_ = 0;
  rebuilt_this_tick_ = rebuilt;
  const int cut = substeps_ - run;
  ++snap_.stats.wakes;
  snap_.stats.substeps_cut += static_cast<std::uint64_t>(cut);
  // A wake that rebuilt the simulation (allowed to take long) is not counted against real time.
  rt_window_run_ += static_cast<std::uint64_t>(rebuilt ? substeps_ : run);
  rt_window_owed_ += static_cast<std::uint64_t>(substeps_);
  Publish();
  return run;
}

void ServoLoop::RefreshStats() {
  // One histogram per tick, spread over three ticks, so that no tick pays for all three scans.
  const std::uint64_t phase = snap_.tick % static_cast<std::uint64_t>(config_.stats_interval_ticks);
  if (phase == 0) snap_.stats.period = Summarize(*period_hist_);
  if (phase == 1) snap_.stats.jitter = Summarize(*jitter_hist_);
  if (phase == 2) snap_.stats.tick_time = Summarize(*tick_hist_);
}

void ServoLoop::RecordPeriod(double period_s) {
  period_hist_->Add(period_s);
  jitter_hist_->Add(std::abs(period_s - static_cast<double>(wake_ns_) * 1e-9));
}

void ServoLoop::RunTicks(int n) {
  for (int i = 0; i < n; ++i) {
    Tick();
    rebuilt_this_tick_ = false;
  }
}

void ServoLoop::Start(LoopClock clock) {
  if (running()) return;
  stop_requested_.store(false, std::memory_order_release);
  running_.store(true, std::memory_order_release);
  hook_ = FrameHook{&ServoLoop::HookTrampoline, this};
  last_hook_start_ns_ = 0;
  tick_count_.store(snap_.tick, std::memory_order_release);
  if (clock == LoopClock::kDeviceScheduler) {
    // Everything the scheduler thread's ticks touch is set before the hook goes in.
    hooked_device_ = device_;
    snap_.clock = LoopClock::kDeviceScheduler;
    if (hooked_device_->SetFrameHook(&hook_)) {
      thread_ = std::thread(&ServoLoop::WatchdogMain, this);
      return;
    }
    hooked_device_ = nullptr;
  }
  snap_.clock = LoopClock::kOwnThread;
  thread_ = std::thread(&ServoLoop::ThreadMain, this);
}

void ServoLoop::HookTrampoline(void* self) { static_cast<ServoLoop*>(self)->SchedulerTick(); }

void ServoLoop::SchedulerTick() {
  const std::uint64_t start = NowNs();
  if (last_hook_start_ns_ != 0) {
    const std::uint64_t period_ns = start - last_hook_start_ns_;
    RecordPeriod(static_cast<double>(period_ns) * 1e-9);
    if (period_ns > 2 * wake_ns_) ++snap_.stats.overruns;
    if (rate_window_ticks_ == 0) rate_window_start_ns_ = last_hook_start_ns_;
    ++rate_window_ticks_;
    if (start - rate_window_start_ns_ >= 1000000000ull) {
      snap_.stats.rate_hz =
          static_cast<double>(rate_window_ticks_) / (static_cast<double>(start - rate_window_start_ns_) * 1e-9);
      rate_window_ticks_ = 0;
    }
  }
  if (last_hook_start_ns_ != 0 &&
      start - last_hook_start_ns_ > static_cast<std::uint64_t>(config_.gap_ticks) * wake_ns_) {
    safety_.Reramp();  // the scheduler came back after a gap: the force ramps back in
  }
  last_hook_start_ns_ = start;
  snap_.running_thread = true;
  RunWake(start);  // the wake period's ticks, inside the device's frame
  rebuilt_this_tick_ = false;
  tick_count_.store(snap_.tick, std::memory_order_release);
}

void ServoLoop::WatchdogMain() {
  const auto stall_ns = static_cast<std::uint64_t>(config_.scheduler_stall_timeout * 1e9);
  std::uint64_t seen = tick_count_.load(std::memory_order_acquire);
  std::uint64_t seen_at = NowNs();
  while (!stop_requested_.load(std::memory_order_acquire)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    const std::uint64_t now = NowNs();
    const std::uint64_t ticks = tick_count_.load(std::memory_order_acquire);
    if (ticks != seen) {
      seen = ticks;
      seen_at = now;
    }
    const bool failed = hooked_device_->error() != DeviceError::kNone;
    const bool stalled = now - seen_at > stall_ns;
    if (!failed && !stalled) continue;
    // Take the ticks back: after SetFrameHook(nullptr) returns the scheduler never runs a tick again.
    hooked_device_->SetFrameHook(nullptr);
    if (active_ != DeviceKind::kMouse) {
      FallBackToMouse(Notice::kDeviceError, "%s %s: zero force, switched to the mouse", ToString(active_).data(),
                      failed ? ToString(hooked_device_->error()).data() : "stalled");
    }
    hooked_device_ = nullptr;
    snap_.clock = LoopClock::kOwnThread;
    ThreadMain();  // carry on at 1 kHz on the loop's own clock until Stop()
    return;
  }
  hooked_device_->SetFrameHook(nullptr);
  hooked_device_ = nullptr;
}

void ServoLoop::Stop() {
  if (!thread_.joinable()) return;
  stop_requested_.store(true, std::memory_order_release);
  thread_.join();
  running_.store(false, std::memory_order_release);
  device_->WriteForce(Eigen::Vector3d::Zero());
  // A final snapshot with every summary up to date.
  snap_.stats.period = Summarize(*period_hist_);
  snap_.stats.jitter = Summarize(*jitter_hist_);
  snap_.stats.tick_time = Summarize(*tick_hist_);
  snap_.running_thread = false;
  snapshots_->Write(snap_);
}

void ServoLoop::ThreadMain() {
  rate_window_ticks_ = 0;
  // Best effort: a real-time priority when the process may have one (otherwise the default policy).
  sched_param sp{};
  sp.sched_priority = sched_get_priority_min(SCHED_FIFO) + 10;
  snap_.stats.realtime_priority = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;

  const std::uint64_t period_ns = wake_ns_;  // one wake: the ticks of this much simulated time
  rt_window_start_ns_ = 0;
  std::uint64_t next = NowNs() + period_ns;
  std::uint64_t last_start = 0;
  bool skip_period = true;  // the first period, and the one after a rebuild, are not measured
  while (!stop_requested_.load(std::memory_order_acquire)) {
    const timespec deadline = ToTimespec(next);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    }
    const std::uint64_t start = NowNs();
    const bool woke_late = start > next + period_ns;  // slept through a whole period
    if (!skip_period) RecordPeriod(static_cast<double>(start - last_start) * 1e-9);
    last_start = start;
    if (rate_window_ticks_ == 0) rate_window_start_ns_ = start;
    ++rate_window_ticks_;
    if (start - rate_window_start_ns_ >= 1000000000ull) {
      snap_.stats.rate_hz =
          static_cast<double>(rate_window_ticks_ - 1) / (static_cast<double>(start - rate_window_start_ns_) * 1e-9);
      rate_window_ticks_ = 1;
      rate_window_start_ns_ = start;
    }

    RunWake(start);

    const bool rebuilt = rebuilt_this_tick_;
    rebuilt_this_tick_ = false;
    next += period_ns;
    const std::uint64_t end = NowNs();
    // An overrun: this tick missed the next deadline (it ended after it, or started a period late).
    const bool missed = woke_late || end > next;
    if (!skip_period && !rebuilt) {
      if (missed) {
        ++snap_.stats.overruns;
        ++consecutive_overruns_;
      } else {
        consecutive_overruns_ = 0;
      }
    }
    skip_period = rebuilt;                   // the period after a rebuild is not measured either
    if (end > next) next = end + period_ns;  // skip missed deadlines instead of bursting to catch up
    if (consecutive_overruns_ >= config_.max_consecutive_overruns) {
      consecutive_overruns_ = 0;
      if (active_ != DeviceKind::kMouse && device_->info().renders_force) {
        FallBackToMouse(Notice::kDeadlineMisses, "%d deadline misses in a row: zero force, switched to the mouse",
                        config_.max_consecutive_overruns);
        snap_.device = active_;
        snap_.f_D_sent.setZero();
        snapshots_->Write(snap_);
      }
    }
  }
}

}  // namespace kinhaptics::haptics
