// The headless runner: haptics::ServoLoop driven tick by tick in simulated time with the scripted hand.
#include "kinhaptics/scenes/runner.h"

#include "kinhaptics/scenes/params.h"
#include "kinhaptics/text/number_text.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "kinhaptics/haptics/mapping.h"
#include "kinhaptics/haptics/mouse_device.h"
#include "kinhaptics/haptics/scripted_hand.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::scenes {
using evaluation::kObstacleTolerance;
using evaluation::TrialMetrics;
using evaluation::TrialRecorder;
using evaluation::TrialResult;
using evaluation::UtcTimestamp;
static_assert(kMaxRunTimeout == evaluation::kMaxTrialTime, "the results log holds the longest run");
namespace {

using engine::MechanismKind;

// After the hand has finished its path, E gets this long to settle onto the target before the run counts
// as blocked [s] (the dynamic linkage lags the stylus by well under a second at the default K_c and B_c).
constexpr double kSettleTime = 1.0;
// While the hand walks its path: when its target advanced less than kStallFraction of the case's speed
// times kStallWindow in the last kStallWindow [s], the hand is held (by a stop, a singularity wall or
// friction it cannot overcome) and the run counts as blocked at once instead of waiting for the time-out.
// A friction F slows the hand to (1 - F / 4 N) of its speed (scripted_hand.h): the default scene's
// c = 0.6 N leaves it above 85 %, far from the 2 % that count as a stall.
constexpr double kStallWindow = 1.0;
constexpr double kStallFraction = 0.02;
// Refresh period of the progress line [s].
constexpr double kProgressPeriod = 0.25;

// The shortest text that reads back as v, for messages that echo a value.
std::string Shortest(double v) {
  char buf[32];
  // Whole numbers as integers (4000000, not 4e+06), the rest in their shortest round-trip form.
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    const auto r = std::to_chars(buf, buf + sizeof(buf), static_cast<long long>(v));
    return std::string(buf, r.ptr);
  }
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

std::string BehaviourName(engine::Behaviour b) { return b == engine::Behaviour::kKinematic ? "kinematic" : "dynamic"; }

const StudyCase& FindCase(const Scene& scene, const RunOptions& o) {
  if (scene.cases.empty()) throw std::invalid_argument("--case: the scene " + scene.path + " has no study case");
  if (o.case_name.empty()) {
    for (const auto& c : scene.cases) {
      if (!o.mechanism || c.mechanism == *o.mechanism) return c;
    }
    throw std::invalid_argument("--mechanism: the scene has no case for " +
                                std::string(engine::ToString(*o.mechanism)));
  }
  const StudyCase* c = o.mechanism ? scene.FindCase(o.case_name, *o.mechanism) : scene.FindCase(o.case_name);
  if (c == nullptr) {
    std::string names;
    for (const auto& k : scene.cases)
      names += (names.empty() ? "" : ", ") + std::string(engine::ToString(k.mechanism)) + "/" + k.name;
    throw std::invalid_argument(
        "--case: no case named '" + o.case_name + "'" +
        (o.mechanism ? " for the " + std::string(engine::ToString(*o.mechanism)) : std::string()) +
        " (cases: " + names + ")");
  }
  return *c;
}

// The speeds of segments [first, last) of the case's path (origin, waypoints, target); empty when the case
// has none (the hand's one speed then).
std::vector<double> SegmentSpeeds(const StudyCase& c, std::size_t first, std::size_t last) {
  if (c.segment_speeds.empty() || first >= last) return {};
  return {c.segment_speeds.begin() + static_cast<std::ptrdiff_t>(first),
          c.segment_speeds.begin() + static_cast<std::ptrdiff_t>(last)};
}

Eigen::Vector3d ToDevice(const haptics::WorkspaceMapping& m, const Eigen::Vector2d& p_W) {
  return haptics::SceneToDevice(m, p_W);
}

// The trace is written through a fixed buffer, flushed to the stream when nearly full: formatting must cost
// well under a microsecond per tick (the kinematic runs aim at 1000x real time, trace included).
class TraceWriter {
 public:
  explicit TraceWriter(std::ostream* os) : os_(os) {}
  ~TraceWriter() { Flush(); }
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  // Fixed point with kTraceDecimals decimals: exact and identical on every platform that rounds IEEE
  // doubles the same way; values beyond +-9e12 or non-finite fall back to to_chars.
  void Number(double v) {
    // A local cursor: stores through char* would otherwise force a reload of p_ after every digit.
    char* p = p_;
    const double scaled = v * kTraceScale;
    if (!(std::abs(scaled) < 9e18) || !std::isfinite(v)) {
      const auto r = std::to_chars(p, p + 32, v);
      p = r.ptr;
    } else {
      // Round half away from zero (as llround), without the libm call.
      auto n = static_cast<long long>(scaled + (scaled >= 0 ? 0.5 : -0.5));
      if (n < 0) {
        *p++ = '-';
        n = -n;
      }
      const auto whole = static_cast<unsigned long long>(n) / kTraceScaleInt;
      auto frac = static_cast<unsigned>(static_cast<unsigned long long>(n) % kTraceScaleInt);
      if (whole < 10) {
        *p++ = static_cast<char>('0' + whole);  // the common case: every traced quantity is O(1)
      } else {
        p = std::to_chars(p, p + 24, whole).ptr;
      }
      *p++ = '.';
      static_assert(kTraceDecimals == 6, "three digit pairs below");
      for (int i = 4; i >= 0; i -= 2) {
        const unsigned pair = frac % 100;
        frac /= 100;
        p[i] = kDigitPairs[2 * pair];
        p[i + 1] = kDigitPairs[2 * pair + 1];
      }
      p += kTraceDecimals;
    }
    *p++ = ',';
    p_ = p;
  }
  void Int(int v) {
    p_ = std::to_chars(p_, p_ + 12, v).ptr;
    *p_++ = ',';
  }
  void EndRow() {
    p_[-1] = '\n';  // replaces the last comma
    if (p_ - buf_ > static_cast<std::ptrdiff_t>(sizeof(buf_) - kMaxRow)) Flush();
  }
  void Flush() {
    if (os_ != nullptr && p_ != buf_) os_->write(buf_, p_ - buf_);
    flushed_ += static_cast<std::uint64_t>(p_ - buf_);
    p_ = buf_;
  }
  // Bytes of rows written so far, flushed or not; one more row never adds more than kMaxRow.
  std::uint64_t Bytes() const { return flushed_ + static_cast<std::uint64_t>(p_ - buf_); }
  static constexpr std::size_t kMaxRow = 2048;  // 28 fields of at most ~40 characters each, with margin

 private:
  static constexpr const char* kDigitPairs =
      "00010203040506070809101112131415161718192021222324252627282930313233343536373839"
      "40414243444546474849505152535455565758596061626364656667686970717273747576777879"
      "8081828384858687888990919293949596979899";
  static constexpr int kTraceDecimals = 6;  // 1 um, 1 urad, 1 uN: far below anything a hand resolves
  static constexpr double kTraceScale = 1e6;
  static constexpr unsigned long long kTraceScaleInt = 1000000ull;
  std::ostream* os_;
  std::uint64_t flushed_ = 0;
  char buf_[1 << 16];
  char* p_ = buf_;
};

void TraceRow(TraceWriter& w, const haptics::Snapshot& s) {
  const engine::StepOutput& o = s.step;
  w.Number(o.time);
  w.Int(s.engaged ? 1 : 0);
  for (double v : {s.p_WProxy.x(), s.p_WProxy.y(), o.p_WE.x(), o.p_WE.y(), o.q.x(), o.q.y(), o.theta3, o.theta4}) {
    w.Number(v);
  }
  for (int v : {o.mode.posture, o.mode.working.s1, o.mode.working.s2, o.mode.assembly}) w.Int(v);
  for (double v : {o.index_j, o.index_a, o.index_b, o.limit_index, o.definer, o.f_coupler_W.x(), o.f_coupler_W.y(),
                   o.f_friction_W.x(), o.f_friction_W.y(), s.f_D_sent.x(), s.f_D_sent.y(), o.loop_gap,
                   s.f_D_command.x(), s.f_D_command.y()}) {
    w.Number(v);
  }
  w.EndRow();
}

}  // namespace

engine::ObstacleSet CaseObstacles(const StudyCase& c) {
  engine::ObstacleSet o;
  o.collide_links = c.collide_links;
  for (const Obstacle& ob : c.obstacles) {
    if (o.count == engine::kMaxObstacles) break;
    o.discs[static_cast<std::size_t>(o.count++)] = {ob.p_WC, ob.radius};
  }
  return o;
}

std::string TraceHeader() {
  return "time_s,engaged,proxy_x,proxy_y,e_x,e_y,theta1,theta2,theta3,theta4,posture,working_s1,working_s2,"
         "assembly,index_j,index_a,index_b,limit_index,definer,f_coupler_x,f_coupler_y,f_friction_x,f_friction_y,"
         "f_sent_x,f_sent_y,loop_gap,f_intended_x,f_intended_y";
}

RunSummary RunCase(const Scene& scene, const RunOptions& o) {
  haptics::DeviceKind kind{};
  if (!haptics::ParseDeviceKind(o.device, &kind) || kind != haptics::DeviceKind::kScripted) {
    std::string why = "--device: only \"scripted\" runs headless";
    why += haptics::ParseDeviceKind(o.device, &kind) ? " (the mouse, the stylus and the haply need the GUI)"
                                                     : " (the devices: mouse, scripted, stylus, haply)";
    why += ", got \"";
    why += o.device;
    why += "\"";
    throw std::invalid_argument(why);
  }
  const StudyCase& c = FindCase(scene, o);
  const MechanismSetup& setup = scene.Setup(c.mechanism);
  const double timeout = o.timeout.value_or(c.timeout);
  if (!(timeout > 0) || !(timeout <= kMaxRunTimeout)) {
    std::ostringstream os;
    os << "--timeout: must be > 0 and at most " << kMaxRunTimeout << " [s], got " << timeout;
    throw std::invalid_argument(os.str());
  }

  haptics::ServoLoopConfig cfg;
  cfg.sim = setup.params;
  if (o.behaviour) cfg.sim.behaviour = *o.behaviour;
  const engine::ObstacleSet obstacles = CaseObstacles(c);
  if (o.obstacles_physical) cfg.sim.obstacles = obstacles;
  cfg.start_mode = c.start_mode;
  cfg.start_p_WE = c.p_WOrigin;  // the Reset below places E there again (and names an unreachable origin)
  cfg.start_device = haptics::DeviceKind::kScripted;
  cfg.force_feedback = o.force_feedback;
  cfg.period = cfg.sim.dt;
  cfg.scripted_mapping = haptics::WorkspaceMapping{};  // D is W: the hand walks in scene metres

  haptics::ScriptedHandParams hp;
  hp.speed = c.speed;
  hp.stiffness = c.hand.stiffness;
  hp.damping = c.hand.damping;
  hp.max_lead = c.hand.max_lead;
  hp.mass = c.hand.mass;
  hp.dt = cfg.sim.dt;
  // The stall test's yardstick: the slowest speed the hand is asked for.
  double slowest = c.speed;
  for (double v : c.segment_speeds) slowest = std::min(slowest, v);
  haptics::MouseDevice mouse;
  haptics::ScriptedHand hand(hp);
  // Said with the scene's keys (a flag such as --behaviour dynamic can make the scene's values refused).
  if (auto e = engine::Validate(cfg.sim)) throw std::invalid_argument(FaultText(*e, engine::Kind(cfg.sim)));
  haptics::ServoLoop loop(cfg, {&mouse, &hand, nullptr});

  RunSummary sum;
  sum.scene = scene.path;
  sum.case_name = c.name;
  sum.mechanism = std::string(engine::ToString(c.mechanism));
  sum.device = o.device;
  sum.behaviour = BehaviourName(cfg.sim.behaviour);
  if (!loop.simulation().Reset(c.p_WOrigin, c.start_mode)) {
    throw std::invalid_argument("--case: the origin of " + c.name + " is unreachable in its start mode");
  }

  // Legs of the hand's path: split at the mode change when there is one.
  const bool change = o.apply_mode_change && c.mode_change.has_value();
  const int split = change ? c.mode_change->after_waypoint : -1;
  std::vector<Eigen::Vector2d> all{c.p_WOrigin};
  all.insert(all.end(), c.waypoints.begin(), c.waypoints.end());
  all.push_back(c.p_WTarget);
  std::vector<Eigen::Vector3d> leg;
  const auto& map = cfg.scripted_mapping;
  const int last_first_leg = change ? split : static_cast<int>(all.size()) - 1;
  for (int i = 0; i <= last_first_leg; ++i) leg.push_back(ToDevice(map, all[i]));
  if (leg.size() == 1) {
    leg.push_back(leg.front());  // a hold at the origin
    hand.SetPath(leg);
  } else {
    hand.SetPath(leg, SegmentSpeeds(c, 0, leg.size() - 1));
  }

  if (o.trace != nullptr) *o.trace << TraceHeader() << "\n";
  if (o.trace_every < 1)
    throw std::invalid_argument("--trace-every: must be >= 1, got " + std::to_string(o.trace_every));
  const std::int64_t trace_every = o.trace_every;
  const std::uint64_t header_bytes = TraceHeader().size() + 1;
  const std::uint64_t trace_budget = o.trace_max_bytes > header_bytes ? o.trace_max_bytes - header_bytes : 0;
  // Heap-allocated once per run (64 KiB), never inside the loop.
  auto trace = std::make_unique<TraceWriter>(o.trace);
  const double ticks_wanted = std::ceil(timeout / cfg.sim.dt);
  if (!(ticks_wanted <= kMaxRunTicks)) {
    // To 12 digits: 1e7 ticks x 1e-5 s is 100 s, not 100.00000000000001.
    const double bound = text::RoundSignificant(kMaxRunTicks * cfg.sim.dt, 12);
    std::string why = o.timeout ? std::string("--timeout") : "case.timeout of " + c.name;
    why += ": " + Shortest(timeout) + " s at " + std::string(KeyOf(mechanisms::ParamId::kDt)) + " = " +
           Shortest(cfg.sim.dt) + " s is " + Shortest(ticks_wanted) + " ticks, more than the " +
           Shortest(kMaxRunTicks) + " a run may take (a time-out of at most " + Shortest(bound) + " s at this dt)";
    throw std::invalid_argument(why);
  }
  const auto max_ticks = static_cast<std::int64_t>(ticks_wanted);
  const auto wall0 = std::chrono::steady_clock::now();
  double next_progress = o.progress_after;
  bool progress_shown = false;
  bool mode_pending = false, mode_done = !change;
  TrialRecorder trial;  // the metrics, from the catch
  double done_since = -1;
  double stall_since = -1, stall_progress = 0;  // start of the current stall window, hand progress then
  engine::Mode prev_mode = loop.simulation().state().mode;
  bool skip_crossing_check = false;
  sum.stop_reason = "timeout";

  for (std::int64_t tick = 0; tick < max_ticks; ++tick) {
    loop.Tick();
    const haptics::Snapshot& s = loop.last();
    const engine::StepOutput& out = s.step;
    if (o.trace != nullptr && !sum.trace_capped && tick % trace_every == 0) {
      if (trace->Bytes() + TraceWriter::kMaxRow > trace_budget) {
        sum.trace_capped = true;
      } else {
        TraceRow(*trace, s);
        ++sum.trace_rows;
      }
    }
    if (o.on_tick) o.on_tick(s);
    ++sum.ticks;

    if (!skip_crossing_check && !mechanisms::SameMode(c.mechanism, out.mode, prev_mode)) ++sum.singularity_crossings;
    skip_crossing_check = false;
    prev_mode = out.mode;

    if (mode_pending) {
      // The command was applied at the start of this tick.
      mode_pending = false;
      mode_done = true;
      if (mechanisms::SameMode(c.mechanism, out.mode, c.mode_change->mode)) {
        ++sum.mode_changes;
      } else {
        sum.stop_reason = "mode change rejected";
        break;
      }
      std::vector<Eigen::Vector3d> rest{s.p_D};
      for (std::size_t i = static_cast<std::size_t>(split) + 1; i < all.size(); ++i)
        rest.push_back(ToDevice(map, all[i]));
      hand.SetPath(rest, SegmentSpeeds(c, static_cast<std::size_t>(split), all.size() - 1));
      done_since = -1;
      stall_since = -1;
    }

    if (!sum.caught) {
      if (s.engaged && (out.p_WE - c.p_WOrigin).norm() <= c.catch_radius) {
        sum.caught = true;
        trial.Start(out.time, out.p_WE);
      }
    }
    if (o.on_tick_caught) o.on_tick_caught(s, sum.caught);
    if (sum.caught) {
      sum.loop_gap_max_m = std::max(sum.loop_gap_max_m, out.loop_gap);
      // The penetration measured here, from the case's discs (they may be left out of the simulation).
      double penetration = 0;
      for (int i = 0; i < obstacles.count; ++i) {
        const engine::Disc& d = obstacles.discs[static_cast<std::size_t>(i)];
        penetration = std::max(penetration, d.radius - (out.p_WE - d.p_WC).norm());
      }
      trial.Add(s, cfg.sim.dt, penetration);
      if (trial.metrics().obstacle_penetration_max_m > kObstacleTolerance) {
        sum.stop_reason = "entered obstacle";
        break;
      }
      if (mode_done && (out.p_WE - c.p_WTarget).norm() <= c.catch_radius) {
        sum.reached = true;
        sum.stop_reason = "reached";
        break;
      }
    }

    if (sum.caught && !hand.done() && !mode_pending) {
      if (stall_since < 0 || hand.progress() - stall_progress >= kStallFraction * slowest * kStallWindow) {
        stall_since = out.time;
        stall_progress = hand.progress();
      } else if (out.time - stall_since >= kStallWindow) {
        sum.stop_reason = "blocked";
        break;
      }
    }

    if (hand.done()) {
      if (done_since < 0) done_since = out.time;
      if (!mode_done && !mode_pending && sum.caught) {
        // At the mode-change point: change the mode (the runner's "click"), continue next tick.
        loop.Send(haptics::Command::SetMode(c.mode_change->mode));
        mode_pending = true;
        skip_crossing_check = true;
      } else if (mode_done && out.time - done_since > kSettleTime) {
        sum.stop_reason = "blocked";
        break;
      }
    }

    if (o.progress != nullptr && (tick & 255) == 0) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      if (wall >= next_progress) {
        char line[160];
        std::snprintf(line, sizeof(line), "\rkinhaptics run: %s/%s %.1f of %.1f s simulated (%.0fx real time)   ",
                      sum.mechanism.c_str(), c.name.c_str(), out.time, timeout, out.time / wall);
        *o.progress << line << std::flush;
        next_progress = wall + kProgressPeriod;
        progress_shown = true;
      }
    }
  }
  trace->Flush();
  if (progress_shown) *o.progress << "\n";
  static_cast<TrialMetrics&>(sum) = trial.metrics();  // all 0 when E was never caught
  sum.overruns = loop.last().stats.overruns;
  sum.friction_c_n = loop.last().friction_fit.c_rendered;
  sum.friction_fitted = loop.last().friction_fit.fitted;
  sum.felt_c_n = sum.friction_c_n;  // also when E was never caught: the law the run rendered
  sum.felt_scale = loop.last().friction_fit.scale();
  return sum;
}

std::string SummaryJson(const RunSummary& s) {
  nlohmann::ordered_json j;
  j["scene"] = s.scene;
  j["case"] = s.case_name;
  j["mechanism"] = s.mechanism;
  j["device"] = s.device;
  j["behaviour"] = s.behaviour;
  j["reached"] = s.reached;
  j["time_s"] = s.time_s;
  j["index_min"] = s.index_min;
  j["index_max"] = s.index_max;
  j["path_length_m"] = s.path_length_m;
  j["force_max_n"] = s.force_max_n;
  j["singularity_crossings"] = s.singularity_crossings;
  j["mode_changes"] = s.mode_changes;
  j["loop_gap_max_m"] = s.loop_gap_max_m;
  j["obstacle_contacts"] = s.obstacle_contacts;
  j["obstacle_penetration_max_m"] = s.obstacle_penetration_max_m;
  j["ticks"] = s.ticks;
  j["overruns"] = s.overruns;
  j["stop_reason"] = s.stop_reason;
  j["force_clipped_s"] = s.force_clipped_s;
  j["force_error_max_n"] = s.force_error_max_n;
  j["friction_c_n"] = s.friction_c_n;
  j["friction_fitted"] = s.friction_fitted;
  j["friction_scale"] = s.felt_scale;
  return j.dump();
}

TrialResult ToTrialResult(const RunSummary& s, const std::string& participant, bool force_feedback) {
  TrialResult r;
  r.timestamp = UtcTimestamp();
  r.participant = participant;
  r.scene = s.scene;
  r.case_name = s.case_name;
  r.mechanism = s.mechanism;
  r.device = s.device;
  r.force_feedback = force_feedback;
  r.behaviour = s.behaviour;
  r.reached = s.reached;
  static_cast<TrialMetrics&>(r) = s;
  return r;
}

int RunDefaultCaseHeadless(std::ostream& out) {
  const Scene scene = DefaultScene();
  RunOptions o;
  const RunSummary s = RunCase(scene, o);
  out << SummaryJson(s) << "\n";
  return s.reached ? 0 : 1;
}

}  // namespace kinhaptics::scenes
