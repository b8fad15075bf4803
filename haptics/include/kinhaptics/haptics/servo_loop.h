#pragma once
/// The servo loop: one Tick() = read device -> map to the scene -> the allowance of the force envelope
/// (engage ramp, peak budget; force_envelope.h) -> engine Simulation::Step (coupler + stick-slip friction,
/// both limited to the allowance there, so that the linkage feels the coupler force the hand feels) -> map
/// the force to the device (+ virtual plane, within what the allowance leaves) -> safety (non-finite, zero
/// when not held) -> force-feedback switch -> write force, like CHAI3D's renderHaptics(). The scene's
/// friction law is fitted into the active device's envelope (FitFrictionLaw; Snapshot::friction_fit).
/// A tick steps the simulation by dt (simulation.dt, 1e-5 to 0.01 s). The threaded loop runs in real time: it
/// wakes at most at 1 kHz (once per dt when dt >= 1 ms) and each wake runs the SubstepsPerWake(dt) ticks of one
/// wake period, each reading the device and writing its force, then publishes one snapshot (and one tick-trace
/// sample). A wake's ticks stop when they have
/// used ServoLoopConfig::wake_budget of the wake period, so that the thread always sleeps (the rest of the
/// machine, e.g. the GUI's thread, keeps its share); the ticks cut are counted and the loop says it is behind
/// real time (LoopStats::behind, realtime_factor).
/// Four ways to run it:
///   Start():      its own thread, waking on absolute deadlines (clock_nanosleep TIMER_ABSTIME on
///                 CLOCK_MONOTONIC); period, jitter and tick-time histograms are kept;
///   Start(LoopClock::kDeviceScheduler): inside the active device's scheduler (OpenHaptics: the HD callback,
///                 through Device::SetFrameHook), with a watchdog thread that, on a device error or a stall,
///                 removes the hook and carries on at 1 kHz on its own clock with the mouse;
///   RunTicks(n):  n ticks back to back in simulated time, on the caller's thread (headless runner, tests);
///   Tick():       one tick from any single driver (e.g. a device scheduler callback).
/// Threads: state leaves the loop only as Snapshot values through a TripleBuffer (ReadSnapshot, one reader);
/// commands enter only through a bounded SPSC queue (Send, one producer) and are applied between ticks.
/// A tick never allocates, blocks or throws, with one documented exception: a kSetParams command rebuilds
/// the simulation (Bullet allocates), as kSetCompare builds or frees the compare ghost (compare_ghost.h); the
/// tick that applies it is counted (LoopStats::rebuild_ticks) and its period is not counted as an overrun. (Rebuilding
/// off-thread and swapping was not chosen: SetParams starts from the current configuration, which only the ticking
/// thread may read.) Repeated deadline misses (a tick starting a whole period late, max_consecutive_overruns times in a
/// row) or a device error while a force device is active: the force goes to zero and the loop falls back to the mouse,
/// with a notice in the snapshot.

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <thread>

#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/haptics/compare_ghost.h"
#include "kinhaptics/haptics/device.h"
#include "kinhaptics/haptics/force_envelope.h"
#include "kinhaptics/haptics/lockfree.h"
#include "kinhaptics/haptics/mapping.h"
#include "kinhaptics/haptics/mouse_device.h"
#include "kinhaptics/haptics/safety.h"
#include "kinhaptics/haptics/timing_stats.h"

namespace kinhaptics::haptics {

/// Why the loop changed something on its own, or refused a command (codes cross threads; the snapshot also
/// carries a NUL-terminated message).
enum class Notice : std::uint8_t {
  kNone,
  kDeviceError,     ///< the active device failed: zero force, fell back to the mouse
  kDeadlineMisses,  ///< repeated overruns with a force device: zero force, fell back to the mouse
  kDeviceNotReady,  ///< kSelectDevice for a device that is absent or not open
  kParamsRejected,  ///< kSetParams failed (message: the engine's text)
  kModeRejected,    ///< kSetMode / kReset / kResetJoints unreachable
  kNonFinite,       ///< a non-finite force was replaced by zero (counted)
  kForcesPaused,    ///< the device reported a force error: the force ramps down to zero, the stylus stays
  kForcesResumed,   ///< the force error cleared: the force ramps back in
};
std::string_view ToString(Notice n);

enum class CommandKind : std::uint8_t {
  kSetMode,           ///< mode
  kSetParams,         ///< params (rebuilds: see the header comment)
  kSelectDevice,      ///< device
  kSetForceFeedback,  ///< flag: on / off (off keeps every cue, sends zero force)
  kReset,             ///< p_WE, mode: put E there at rest
  kResetJoints,       ///< q, assembly
  kSetMapping,        ///< device, mapping
  kResetStats,        ///< clear the timing histograms and counters
  kSetCompare,        ///< flag: the compare ghost on / off (on builds it: counted like kSetParams)
};

/// One command; fill the fields its kind reads (the factories do).
struct Command {
  CommandKind kind = CommandKind::kResetStats;
  engine::Mode mode;
  engine::SimulationParams params;
  DeviceKind device = DeviceKind::kMouse;
  bool flag = false;
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  ///< kReset: p_WE [m]; kResetJoints: q [rad]
  int assembly = 1;
  WorkspaceMapping mapping;

  static Command SetMode(const engine::Mode& m);
  static Command SetParams(const engine::SimulationParams& p);
  static Command SelectDevice(DeviceKind d);
  static Command SetForceFeedback(bool on);
  static Command Reset(const Eigen::Vector2d& p_WE, const engine::Mode& m);
  static Command ResetJoints(const Eigen::Vector2d& q, int assembly_mode);
  static Command SetMapping(DeviceKind d, const WorkspaceMapping& m);
  static Command ResetStats();
  static Command SetCompare(bool on);
};

/// The threaded loop wakes at most this often [Hz] (a device's scheduler at its own rate, about this).
inline constexpr double kMaxWakeRate = 1000.0;
/// The ticks of dt [s] one wake runs: 1 for dt >= 1 ms, else enough for 1 ms (ceil(1 ms / dt)).
int SubstepsPerWake(double dt);

/// Who drives the ticks once started.
enum class LoopClock : std::uint8_t {
  kOwnThread,        ///< the loop's thread, on absolute deadlines
  kDeviceScheduler,  ///< the active device's scheduler callback (falls back to kOwnThread without one)
};

/// Timing and safety counters (seconds unless stated).
struct LoopStats {
  double rate_hz = 0;         ///< wakes per second over the last full second (thread mode; ticks at dt >= 1 ms)
  DurationSummary period;     ///< time between tick starts
  DurationSummary jitter;     ///< |period - nominal period|
  DurationSummary tick_time;  ///< compute time of a tick
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;          ///< ticks that started more than one period late
  std::uint64_t nonfinite = 0;         ///< non-finite forces replaced by zero
  std::uint64_t saturated = 0;         ///< ticks whose force was clamped
  std::uint64_t commands_dropped = 0;  ///< Send() calls refused because the queue was full
  std::uint64_t rebuild_ticks = 0;     ///< ticks that applied kSetParams (allowed to allocate)
  std::uint64_t trace_dropped = 0;     ///< tick samples not queued because the reader fell behind (tick_trace)
  bool realtime_priority = false;      ///< the loop thread got SCHED_FIFO (needs CAP_SYS_NICE or root)
  // Real time (thread and scheduler modes).
  int substeps_per_wake = 1;       ///< SubstepsPerWake(dt) [-]
  std::uint64_t wakes = 0;         ///< wakes of the thread or the device's scheduler
  std::uint64_t substeps_cut = 0;  ///< ticks not run because their wake's budget was used up
  double realtime_factor = 1;      ///< simulated time / wall time over the last quarter second [-]
  bool behind = false;             ///< over the last quarter second, more than 1 % of the ticks were cut: dt is
                                   ///< too small for this machine, the simulation runs slower than real time
};

/// Everything the GUI and recorders need from one tick. Plain data plus fixed-size Eigen members: it crosses
/// threads by assignment through a TripleBuffer (Eigen types are not trivially copyable, but their copies
/// never allocate), never by memcpy or a shared reference.
struct Snapshot {
  std::uint64_t tick = 0;
  engine::StepOutput step;                                ///< the engine's output (E, indices, forces in W)
  Eigen::Vector2d p_WProxy = Eigen::Vector2d::Zero();     ///< the proxy (displayed stylus / mouse point) [m]
  Eigen::Vector2d v_WProxy = Eigen::Vector2d::Zero();     ///< [m/s]
  bool engaged = false;                                   ///< the user holds E (button)
  Eigen::Vector3d p_D = Eigen::Vector3d::Zero();          ///< device position [m]
  Eigen::Vector3d f_D_command = Eigen::Vector3d::Zero();  ///< intended force: the model's, before the envelope [N]
  Eigen::Vector3d f_D_sent = Eigen::Vector3d::Zero();     ///< force written to the device [N]
  Eigen::Vector3d f_D_fade = Eigen::Vector3d::Zero();     ///< part of f_D_sent the fall limit added, hand only [N]
  double friction_ratio = 0;                              ///< F(d) / c [-] (drives the mouse's lag)
  FrictionFit friction_fit;                               ///< the scene's c fitted into the device's envelope
  double force_limit = 0;                                 ///< the envelope's allowance this tick [N, device]
  bool motors_warm = false;                               ///< the device's motors are warm: continuous force at most
  DeviceKind device = DeviceKind::kMouse;
  DeviceError device_error = DeviceError::kNone;
  EngageState engage = EngageState::kReleased;
  bool force_feedback = true;
  bool running_thread = false;
  LoopClock clock = LoopClock::kOwnThread;  ///< who drives the ticks (when running)
  engine::SimulationParams params;          ///< the params in force
  LoopStats stats;
  Notice notice = Notice::kNone;   ///< the latest notice
  std::uint32_t notice_count = 0;  ///< bumps with every notice
  char message[160] = "";          ///< the latest notice's text
  bool compare = false;            ///< the compare ghost runs (kSetCompare)
  engine::StepOutput ghost;        ///< compare: the other behaviour's output, same proxy
};

/// What a reader that times trials needs from every tick (ServoLoopConfig::tick_trace): the GUI's evaluation
/// reads these, not its once-a-frame snapshot, so that a trial's time and outcome do not depend on its frame
/// rate. Plain fixed-size data.
struct TickSample {
  std::uint64_t tick = 0;
  double time = 0;                                 ///< simulated time of the tick [s]
  Eigen::Vector2d p_WE = Eigen::Vector2d::Zero();  ///< [m]
  double definer = 1;                              ///< active definer [-]
  bool engaged = false;
  Eigen::Vector3d f_D_command = Eigen::Vector3d::Zero();  ///< [N]
  Eigen::Vector3d f_D_sent = Eigen::Vector3d::Zero();     ///< [N]
  double c_rendered = 0;                                  ///< friction constant rendered [N]
  int obstacle_contact = -1;
  double obstacle_penetration = -1;  ///< [m]
  DeviceKind device = DeviceKind::kMouse;
  bool force_feedback = true;
  bool compare = false;                                  ///< the compare ghost ran this tick
  Eigen::Vector2d ghost_p_WE = Eigen::Vector2d::Zero();  ///< [m]
  double ghost_definer = 1;                              ///< [-]
  double ghost_force = 0;                                ///< the ghost's force on the proxy [N]
};

struct ServoLoopConfig {
  engine::SimulationParams sim;
  engine::Mode start_mode;
  /// Where E starts (the analytic inverse kinematics in start_mode); unset or unreachable: the engine's
  /// documented start pose (a grid search).
  std::optional<Eigen::Vector2d> start_p_WE;
  SafetyParams safety;
  WorkspaceMapping mouse_mapping{1.0, Eigen::Vector2d::Zero(), 1.0, 0.0, 0.0, false};
  WorkspaceMapping scripted_mapping;
  WorkspaceMapping stylus_mapping;
  DeviceKind start_device = DeviceKind::kMouse;
  bool force_feedback = true;
  double period = 1e-3;  ///< servo period [s]; equals sim.dt
  /// The share of a wake period its ticks may use before the rest are cut [-], in (0, 1): two loops at 0.4
  /// leave a fifth of two cores to the rest of the program. A wake always runs at least one tick.
  double wake_budget = 0.4;
  int max_consecutive_overruns = 5;  ///< deadline misses in a row before falling back [-]
  int stats_interval_ticks = 250;    ///< histograms are summarised into the snapshot this often [-]
  /// kDeviceScheduler: no tick for this long -> fall back [s]; a shorter gap is ridden out, and after any gap
  /// of more than gap_ticks periods (either clock) the force ramps back in from zero.
  double scheduler_stall_timeout = 0.5;
  int gap_ticks = 10;  ///< [-]
  /// Queue a TickSample every tick for one reader (ReadTickSample; threaded: the last tick of each wake, at
  /// most 1 kHz); 4096 samples are held, past that the newest are dropped (counted: LoopStats::trace_dropped).
  bool tick_trace = false;
};

/// The devices the loop may drive (not owned; they outlive the loop). The mouse is required (fallback).
struct ServoDevices {
  MouseDevice* mouse = nullptr;
  Device* scripted = nullptr;
  Device* stylus = nullptr;
};

class ServoLoop {
 public:
  /// Throws std::invalid_argument for invalid sim params, a missing mouse, or period != sim.dt.
  ServoLoop(const ServoLoopConfig& config, const ServoDevices& devices);
  ~ServoLoop();  ///< Stop()s the thread and sends zero force
  ServoLoop(const ServoLoop&) = delete;
  ServoLoop& operator=(const ServoLoop&) = delete;

  /// Producer thread (exactly one): queues a command; false (counted) when the queue is full.
  bool Send(const Command& c);
  /// Consumer thread (exactly one): the newest snapshot; false when none was published since the last call.
  bool ReadSnapshot(Snapshot* out);
  /// Consumer thread (exactly one; tick_trace): the oldest tick sample not read yet; false when none.
  bool ReadTickSample(TickSample* out);

  /// Starts ticking (no-op when running): kOwnThread, or inside the active device's scheduler when it has
  /// one (kDeviceScheduler). Not while something else calls Tick().
  void Start(LoopClock clock = LoopClock::kOwnThread);
  /// Stops and joins the thread; the active device gets zero force; publishes a final snapshot whose
  /// timing summaries are up to date (while running they are refreshed every stats_interval_ticks).
  void Stop();
  bool running() const { return running_.load(std::memory_order_acquire); }

  /// One tick now, on the caller's thread (the only driver while the thread is stopped).
  void Tick();
  /// n ticks back to back in simulated time (no sleeping); the caller's thread, thread stopped.
  void RunTicks(int n);
  /// The last tick's snapshot, for the driving thread only (headless runner, tests).
  const Snapshot& last() const { return snap_; }
  /// The simulation, for the driving thread only (headless runner, tests), thread stopped.
  engine::Simulation& simulation() { return *sim_; }

 private:
  void ThreadMain();
  // One wake (thread or scheduler) that started at start_ns: up to substeps_ ticks within the budget, then
  // one snapshot; the real-time window is kept. Returns the ticks run.
  int RunWake(std::uint64_t start_ns);
  void StepOnce();  // one tick without publishing (Tick = StepOnce + Publish)
  void Publish();   // the snapshot (and tick_trace's sample) of the last tick
  void WatchdogMain();
  static void HookTrampoline(void* self);
  void SchedulerTick();
  void ApplyCommands();
  void Apply(const Command& c);
  void SelectDevice(DeviceKind d, Notice why, const char* message);
  void Post(Notice n, const char* message);
  // Zero force on the active device, the mouse takes over and the notice `why` is posted with the printf-style
  // message (at most 95 characters; no allocation).
  [[gnu::format(printf, 3, 4)]] void FallBackToMouse(Notice why, const char* format, ...);
  Device* DeviceFor(DeviceKind d) const;
  const WorkspaceMapping& MappingFor(DeviceKind d) const;
  void RecordPeriod(double period_s);
  void RefreshStats();
  void PushTickSample();  // tick_trace: this tick's sample to the reader

  ServoLoopConfig config_;
  ServoDevices devices_;
  std::unique_ptr<engine::Simulation> sim_;
  CompareGhost ghost_;  // compare: the other behaviour, stepped with the same input
  void Refit();

  ForceSafety safety_;
  FrictionFit fit_;
  DeviceKind active_;
  Device* device_;
  bool force_feedback_;
  WorkspaceMapping mappings_[3];
  Snapshot snap_;
  DeviceState dev_state_;
  std::unique_ptr<DurationHistogram> period_hist_, jitter_hist_, tick_hist_;
  int consecutive_overruns_ = 0;
  int stale_ticks_ = 0;                   // ticks in a row whose device reading was not fresh
  int substeps_ = 1;                      // SubstepsPerWake(dt)
  int substep_ = 0;                       // the tick's index within its wake (0: the wake's first)
  std::uint64_t wake_ns_ = 1000000;       // substeps_ * dt [ns]
  std::uint64_t rt_window_start_ns_ = 0;  // the real-time window: its first wake's start
  std::uint64_t rt_window_run_ = 0;       //   ticks run in it
  std::uint64_t rt_window_owed_ = 0;      //   ticks its wakes were to run
  bool forces_paused_ = false;            // the active device's forces are paused (force error)
  bool rebuilt_this_tick_ = false;
  std::uint64_t rate_window_start_ns_ = 0;
  std::uint64_t rate_window_ticks_ = 0;
  std::unique_ptr<SpscQueue<Command, 64>> commands_;
  std::unique_ptr<TripleBuffer<Snapshot>> snapshots_;
  std::unique_ptr<SpscQueue<TickSample, 4096>> trace_;  // tick_trace only
  std::atomic<std::uint64_t> commands_dropped_{0};
  FrameHook hook_{};
  Device* hooked_device_ = nullptr;           // set while the device scheduler drives the ticks
  std::uint64_t last_hook_start_ns_ = 0;      // scheduler thread
  std::atomic<std::uint64_t> tick_count_{0};  // for the watchdog
  std::atomic<bool> running_{false};
  std::atomic<bool> stop_requested_{false};
  std::thread thread_;
};

}  // namespace kinhaptics::haptics
