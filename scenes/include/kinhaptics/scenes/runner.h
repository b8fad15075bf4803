#pragma once
/// The headless runner (`kinhaptics run`): drives haptics::ServoLoop tick by tick in simulated time, as fast
/// as the machine allows, with the scripted hand: catch the origin, walk to the target through the case's
/// waypoints, change the mode where the case says so, stop at the target, at the time-out, or as blocked:
/// when the hand has made less than 2 % of its speed's progress along its path in the last second (a stop, a
/// singularity wall or friction holds it), or one second after it finished its path without E reaching the
/// target.
/// Metrics run from the catch to the reach. index_* is the active rendering mode's definer d (1 safe,
/// 0 singular / at a stop), the value that drives the colour cues and the friction.

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <optional>
#include <string>

#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/evaluation/trial_recorder.h"
#include "kinhaptics/haptics/servo_loop.h"
#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::haptics {
struct Snapshot;
}

namespace kinhaptics::scenes {

/// Default cap on a trace file [bytes]: 1 GiB, about 4.8 million rows (~1.3 h of simulated time at 1 kHz).
inline constexpr std::uint64_t kMaxTraceBytes = std::uint64_t{1} << 30;

struct RunOptions {
  std::string case_name;                           ///< empty: the first case (of `mechanism` when given)
  std::optional<engine::MechanismKind> mechanism;  ///< restricts the case lookup
  std::optional<engine::Behaviour> behaviour;      ///< overrides the scene's behaviour
  std::string device = "scripted";                 ///< only "scripted" runs headless
  bool force_feedback = true;                      ///< off: every cue computed, zero force sent
  bool apply_mode_change = true;                   ///< false: ignore the case's mode change (case 3 check)
  std::optional<double> timeout;                   ///< overrides the case's time-out [s]
  /// Test hook: false leaves the case's obstacles out of the simulation (E passes through them), so that the
  /// penetration check alone decides; never false outside the tests.
  bool obstacles_physical = true;
  std::ostream* trace = nullptr;                          ///< per-tick CSV (TraceHeader() first), or none
  int trace_every = 1;                                    ///< one trace row every N ticks (the first tick's always)
  std::uint64_t trace_max_bytes = kMaxTraceBytes;         ///< the trace stops, at a row's end, before this size
  std::ostream* progress = nullptr;                       ///< progress line for long runs, or none
  double progress_after = 1.0;                            ///< wall-clock time before the progress line appears [s]
  std::function<void(const haptics::Snapshot&)> on_tick;  ///< called after every tick (tests), or none
  /// Called after every tick with its snapshot and whether E has been caught yet (compare's recorder), or
  /// empty. Must not throw.
  std::function<void(const haptics::Snapshot&, bool caught)> on_tick_caught;
};

/// What one run measured (the JSON summary's fields): the trial's metrics (TrialRecorder, from the catch to
/// the stop) and the run's own figures.
struct RunSummary : evaluation::TrialMetrics {
  std::string scene, case_name, mechanism, device, behaviour;
  bool reached = false;           ///< E came within catch_radius of the target
  bool caught = false;            ///< the hand caught E at the origin
  int singularity_crossings = 0;  ///< changes of the configuration's own mode not commanded by the runner
  int mode_changes = 0;           ///< mode changes the runner commanded and the engine accepted
  double loop_gap_max_m = 0;      ///< five-bar dynamic: largest |E_leg1 - E_leg2| [m]
  std::uint64_t ticks = 0;        ///< servo ticks run
  std::uint64_t overruns = 0;     ///< the loop's overrun counter (0 in simulated time)
  /// "reached", "timeout", "blocked", "mode change rejected" or "entered obstacle" (E went deeper into an
  /// obstacle than kObstacleTolerance: never reached)
  std::string stop_reason;
  std::uint64_t trace_rows = 0;  ///< rows written to the trace
  bool trace_capped = false;     ///< the trace stopped at RunOptions::trace_max_bytes (the run went on)
  double friction_c_n = 0;       ///< the c rendered: the scene's, or fitted into the device's envelope [N]
  bool friction_fitted = false;  ///< the scene's c did not fit and was scaled down to friction_c_n
};

/// The engine's obstacles of a study case (at most engine::kMaxObstacles; the scene loader caps them).
engine::ObstacleSet CaseObstacles(const StudyCase& c);

/// The trace CSV header (no newline): one row per tick follows.
std::string TraceHeader();
/// Runs one case of the scene. Throws std::invalid_argument naming the flag for an unknown case,
/// mechanism or device (user input); never throws inside the loop.
RunSummary RunCase(const Scene& scene, const RunOptions& options);
/// The summary as one JSON object (keys as in RunSummary, no newline).
std::string SummaryJson(const RunSummary& s);
/// The results-log row of a run.
evaluation::TrialResult ToTrialResult(const RunSummary& s, const std::string& participant, bool force_feedback);
/// For the GUI without a display: runs the default scene's first study case headless and prints the
/// JSON summary and a newline to out. Returns 0 when the target was reached, 1 otherwise.
int RunDefaultCaseHeadless(std::ostream& out);

}  // namespace kinhaptics::scenes
