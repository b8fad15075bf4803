// The GUI's session: the scene, both servo loops, the stylus and its hand-over between the mechanisms, and
// the parameters and commands sent to the loops. No ImGui here (tests/gui/session_test.cpp runs it bare).
#include "session.h"

#include <algorithm>
#include <cstdio>

#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/openhaptics_device.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/workspace_map.h"
#include "kinhaptics/scenes/runner.h"
#include "mode_check.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;
using engine::MechanismKind;

// Minimum time between two kSetParams to one loop [s] (each rebuilds the simulation on the servo thread).
constexpr double kParamsSendInterval = 0.2;

Session::Session(const SessionOptions& options) : options_(options) {
  for (int m = 0; m < 2; ++m) {
    sides_[m] = std::make_unique<Side>();
    sides_[m]->index = m;
  }
  haply_ports_ = HaplyPortsText();
  if (!options_.haply_port.empty()) {
    stylus_ = std::make_unique<haptics::HaplyDevice>(HaplyParamsFor(options_.haply_port));
    stylus_found_ = stylus_->Open();
    stylus_status_ = StylusStatus();
    stylus_side_ = kFiveBar;  // a planar five-bar felt through a five-bar
    // Asked for by name: a board that does not open is an error on screen, not only a status line.
    if (!stylus_found_) device_error_ = "Haply " + stylus_status_ + "; the mouse drives both mechanisms";
  } else if (options_.probe_stylus) {
    stylus_ = std::make_unique<haptics::OpenHapticsDevice>();
    stylus_found_ = stylus_->Open();
    stylus_status_ = StylusStatus();
  } else {
    stylus_status_ = "not probed";
  }
  scenes::Scene scene = scenes::DefaultScene();
  if (!options_.scene_path.empty()) {
    scenes::SceneResult r = scenes::LoadScene(options_.scene_path);
    if (auto* err = std::get_if<scenes::ParseError>(&r)) {
      scene_error_ = err->ToString();  // keep running on the default scene, show the error
    } else {
      scene = std::get<scenes::Scene>(std::move(r));
    }
  }
  scene_ = std::move(scene);
}

Session::~Session() {
  // The loops first: a loop's destructor zeroes its device's force, and the stylus (a member declared after
  // sides_) would be gone by the time sides_ is destroyed.
  for (auto& s : sides_) s->loop.reset();
  if (stylus_) stylus_->Close();
}

void Session::Start(Hooks hooks) {
  hooks_ = std::move(hooks);
  const scenes::Scene scene = scene_;
  ApplyScene(scene);
}

void Session::ApplyScene(const scenes::Scene& scene) {
  hooks_.end_trial_early("a scene was loaded");
  for (auto& s : sides_) {
    if (s->loop) s->loop->Stop();
    s->loop.reset();
  }
  const bool had_scene = sides_[kSerial]->have_snap;
  scene_ = scene;
  scenes::MechanismSetup* setups[2] = {&scene_.serial, &scene_.fivebar};
  for (int m = 0; m < 2; ++m) {
    Side& s = *sides_[m];
    // What a scene does not set stays as it was: a mechanism without its section and without a case in
    // the new scene keeps its parameters and its live mode.
    bool has_case = false;
    for (const scenes::StudyCase& c : scene_.cases) has_case |= mech::Index(c.mechanism) == m;
    if (had_scene && !setups[m]->in_file && !has_case) {
      setups[m]->params = s.params;
      setups[m]->initial_mode = s.snap.step.mode;
    }
    s.params = setups[m]->params;
    s.mode = setups[m]->initial_mode;
    s.trajectory.clear();
    s.have_snap = false;
    s.input_error.clear();
    s.params_pending = false;
  }
  // Place the two base frames side by side: the serial arm's map box left of x = 0, the five-bar's right.
  constexpr double kGap = 0.02;  // half the gap between the two map boxes [m]
  const mech::MapBox bs = mech::DefaultBox(sides_[kSerial]->params.linkage);
  const mech::MapBox bf = mech::DefaultBox(sides_[kFiveBar]->params.linkage);
  sides_[kSerial]->offset = {-kGap - bs.max_W.x(), -(bs.min_W.y() + bs.max_W.y()) / 2};
  sides_[kFiveBar]->offset = {kGap - bf.min_W.x(), -(bf.min_W.y() + bf.max_W.y()) / 2};
  StartLoops();
  current_case_ = scene_.cases.empty() ? -1 : 0;
  if (current_case_ >= 0) SelectCase(current_case_);
}

std::optional<std::string> Session::ReconnectStylus() {
  if (!stylus_) return std::string("stylus: not probed (this run does not use OpenHaptics)");
  for (const auto& sp : sides_) {
    if (haptics::IsForceDevice(sp->snap.device) && sp->snap.device_error == haptics::DeviceError::kNone) {
      return std::string("stylus: working; nothing to reconnect");
    }
  }
  const bool was_found = stylus_found_;
  // No loop reads the stylus now (each fell back to the mouse, or never had it): safe to close and reopen.
  stylus_->Close();
  stylus_found_ = stylus_->Open();
  stylus_status_ = StylusStatus();
  if (!stylus_found_) {
    // The loops keep their pointer to the (closed) device; selecting it fails cleanly until it is back.
    return "stylus: " + stylus_status_;
  }
  device_error_.clear();
  if (!was_found) {
    // The loops were built without a stylus: rebuild them with it (E goes back to the case's origin).
    const scenes::Scene scene = scene_;
    ApplyScene(scene);
    return std::nullopt;
  }
  Side& s = *sides_[stylus_side_];
  s.want_device = haptics::DeviceKind::kStylus;
  s.device_pending = true;
  SendParams(s.index);  // the mapping and the springs' cap for the (maybe different) device
  return std::nullopt;
}

haptics::WorkspaceMapping Session::StylusMapping(const Side& s) const {
  if (!stylus_found_) return haptics::WorkspaceMapping{};
  const mech::MapBox box = mech::DefaultBox(s.params.linkage);
  return haptics::FitStylusMapping(box.min_W, box.max_W, stylus_->info());
}

engine::SimulationParams Session::LoopParams(const Side& s) const {
  engine::SimulationParams p = s.params;
  // The current study case's obstacles, on its mechanism only.
  p.obstacles = engine::ObstacleSet{};
  if (current_case_ >= 0) {
    const scenes::StudyCase& c = scene_.cases[static_cast<std::size_t>(current_case_)];
    if (c.mechanism == s.kind()) p.obstacles = scenes::CaseObstacles(c);
  }
  if (!stylus_found_ || s.index != stylus_side_) return p;
  const double cap = haptics::MaxSceneStiffness(StylusMapping(s), stylus_->info());
  if (p.coupler.stiffness > cap) {
    p.coupler.damping *= cap / p.coupler.stiffness;  // the same time constant B_c / K_c
    p.coupler.stiffness = cap;
  }
  const double hold = haptics::MaxSceneHoldStiffness(StylusMapping(s), stylus_->info());  // one count: <= 0.02 N
  p.friction_stiffness = std::min(p.friction_stiffness, hold);
  return p;
}

void Session::StartLoops() {
  for (auto& sp : sides_) {
    Side& s = *sp;
    haptics::MouseParams mouse_params;
    mouse_params.dt = s.params.dt;  // one read a tick: the mouse's clock is the loop's simulated time
    s.mouse = std::make_unique<haptics::MouseDevice>(mouse_params);
    haptics::ServoLoopConfig cfg;
    cfg.sim = LoopParams(s);
    cfg.stylus_mapping = StylusMapping(s);
    cfg.start_mode = s.mode;
    cfg.period = s.params.dt;
    cfg.force_feedback = force_feedback_;
    cfg.tick_trace = true;  // the evaluation times trials tick by tick (ReadSnapshots)
    haptics::ServoDevices devices;
    devices.mouse = s.mouse.get();
    devices.stylus = stylus_found_ ? stylus_.get() : nullptr;
    // The Haply's side ticks inside the device's exchange, right after the angles arrive (the board paces
    // the loop); a busy desktop's gaps are not deadline misses there, only a stall (HaplyStallTimeout) is.
    const bool haply_here = stylus_found_ && !options_.haply_port.empty() && s.index == stylus_side_;
    if (haply_here) {
      cfg.start_device = haptics::DeviceKind::kStylus;
      // Longer than the device's own stall time-out, so that the device names the fault (the banner says
      // "board stopped answering", not only that the ticks stopped).
      cfg.scheduler_stall_timeout = 1.5 * HaplyStallTimeout();
    }
    s.loop = std::make_unique<haptics::ServoLoop>(cfg, devices);
    s.loop->Tick();  // one tick so that the first snapshot exists before the thread runs
    s.snap = s.loop->last();
    s.have_snap = true;
    s.ticks.clear();
    s.rate_start_tick = s.snap.tick;
    s.rate_start_s = -1;  // the first frame's time (ReadSnapshots)
    if (options_.start_servo_threads) {
      s.loop->Start(haply_here ? haptics::LoopClock::kDeviceScheduler : haptics::LoopClock::kOwnThread);
    }
  }
  if (stylus_found_) {
    sides_[stylus_side_]->loop->Send(haptics::Command::SelectDevice(haptics::DeviceKind::kStylus));
    sides_[stylus_side_]->want_device = haptics::DeviceKind::kStylus;
  }
}

void Session::SendParams(int m) {
  Side& s = *sides_[m];
  s.params_pending = true;
  s.params_changed_s = now_s_;
}

bool Session::SendMode(int m, const engine::Mode& asked) {
  Side& s = *sides_[m];
  // Checked against what the loop will have when the command arrives (a reset or parameters sent earlier in
  // this frame, by the panels or a script), so that the order of one frame's commands does not matter.
  const Eigen::Vector2d p_WE = s.mode_pending && s.reset_p_W ? *s.reset_p_W : s.snap.step.p_WE;
  engine::Mode mode = asked;
  auto refuse = [&](const std::string& what, const std::string& why) {
    s.mode_refusal = what + " refused: " + why + "; " + ReachableText(s.kind(), ReachableModes(s.params, p_WE));
    s.mode = s.snap.step.mode;
    s.mode_pending = false;
    return false;
  };
  if (!mech::IsSerial(s.params.linkage) && (mode.assembly == 0 || mode.working.s1 == 0)) {
    // A working mode alone takes the assembly mode it has at E; an assembly mode alone, the working mode
    // that has it there.
    const auto resolved = ResolveFiveBarMode(s.params, p_WE, s.mode, mode);
    if (!resolved) {
      if (mode.working.s1 == 0) {
        char what[32];
        std::snprintf(what, sizeof what, "assembly %+d", mode.assembly);
        return refuse(what, "no working mode's solution at E has it (it lies beyond a parallel singularity)");
      }
      engine::Mode probe = mode;
      probe.assembly = 1;
      std::string why = WhyModeUnreachable(s.params, p_WE, probe).value_or("no solution at E");
      return refuse(mech::ModeIndexText(s.kind(), mech::ModeIndex(s.kind(), mode)), why);
    }
    mode = *resolved;
  }
  if (auto why = WhyModeUnreachable(s.params, p_WE, mode)) return refuse(mech::ModeText(s.kind(), mode), *why);
  hooks_.mode_sending(m);
  if (s.params_pending) {
    // The parameters go first, as they were set first.
    if (stylus_found_) s.loop->Send(haptics::Command::SetMapping(haptics::DeviceKind::kStylus, StylusMapping(s)));
    s.loop->Send(haptics::Command::SetParams(LoopParams(s)));
    s.params_pending = false;
    s.params_sent_s = now_s_;
  }
  s.mode_refusal.clear();
  s.mode = mode;
  s.mode_pending = true;
  s.mode_sent_tick = s.snap.tick;
  s.loop->Send(haptics::Command::SetMode(mode));
  return true;
}

void Session::SendReset(int m, const Eigen::Vector2d& p_W, const engine::Mode& mode) {
  Side& s = *sides_[m];
  s.mode_refusal.clear();
  s.mode = mode;
  s.mode_pending = true;
  s.mode_sent_tick = s.snap.tick;
  s.reset_p_W = p_W;
  s.loop->Send(haptics::Command::Reset(p_W, mode));
}

void Session::SetCompare(int m, bool on) {
  Side& s = *sides_[m];
  s.compare = on;
  s.loop->Send(haptics::Command::SetCompare(on));
}

void Session::SettleMode(int m) {
  Side& s = *sides_[m];
  // The loop drains its commands at the start of a tick and publishes after it: a snapshot two ticks past
  // the one seen at the send has the answer.
  constexpr std::uint64_t kAnswerTicks = 2;
  const engine::Mode& live = s.snap.step.mode;
  if (s.mode_pending) {
    if (s.snap.tick < s.mode_sent_tick + kAnswerTicks) return;
    s.mode_pending = false;
    s.reset_p_W.reset();
    if (!mech::SameMode(s.kind(), live, s.mode) && s.mode_refusal.empty()) {
      s.mode_refusal = mech::ModeText(s.kind(), s.mode) + " refused by the simulation" +
                       (s.notice.empty() ? std::string() : ": " + s.notice) + "; staying in " +
                       mech::ModeText(s.kind(), live);
    }
  }
  s.mode = live;  // never a mode the mechanism is not in (a dynamic drag may also change it)
}

void Session::SelectCase(int index) {
  if (index < 0 || index >= static_cast<int>(scene_.cases.size())) return;
  hooks_.end_trial_early("the case was changed or restarted");
  current_case_ = index;
  const scenes::StudyCase& c = scene_.cases[static_cast<std::size_t>(index)];
  const int m = mech::Index(c.mechanism);
  hooks_.case_selected(m);
  // The case's obstacles go to its mechanism's loop (and leave the other's) before E is put on the origin.
  for (auto& sp : sides_) sp->loop->Send(haptics::Command::SetParams(LoopParams(*sp)));
  Side& s = *sides_[m];
  SendReset(m, c.p_WOrigin, c.start_mode);
  s.trajectory.clear();
}

bool Session::LoadSceneFile(const std::string& path) {
  scenes::SceneResult r = scenes::LoadScene(path);
  if (auto* err = std::get_if<scenes::ParseError>(&r)) {
    scene_error_ = err->ToString();
    return false;
  }
  scene_error_.clear();
  ApplyScene(std::get<scenes::Scene>(r));
  return true;
}

void Session::MoveStylusTo(int side) {
  if (!stylus_found_ || side == stylus_side_) return;
  sides_[stylus_side_]->loop->Send(haptics::Command::SelectDevice(haptics::DeviceKind::kMouse));
  sides_[stylus_side_]->want_device = haptics::DeviceKind::kMouse;
  sides_[stylus_side_]->device_pending = false;
  stylus_side_ = side;
  sides_[side]->want_device = haptics::DeviceKind::kStylus;
  sides_[side]->device_pending = true;            // selected once the other loop has let go (FlushCommands)
  for (auto& sp : sides_) SendParams(sp->index);  // the springs' cap moves with the stylus (LoopParams)
}

std::string Session::StylusStatus() const {
  if (!stylus_) return "not probed";
  if (stylus_found_) return std::string("found: ") + stylus_->info().name;
  std::string why(haptics::ToString(stylus_->error()));
  if (const auto* haply = dynamic_cast<const haptics::HaplyDevice*>(stylus_.get())) why += ": " + haply->message();
  return "not found (" + why + ")";
}

std::array<double, 2> Session::ServoRates() const {
  std::array<double, 2> r{};
  for (int m = 0; m < 2; ++m) {
    const Side& s = *sides_[m];
    // The loop's own figure once it has a whole second; before that, the ticks counted since the first frame.
    r[static_cast<std::size_t>(m)] = s.snap.stats.rate_hz;
    if (r[static_cast<std::size_t>(m)] <= 0 && s.rate_start_s >= 0 && now_s_ - s.rate_start_s > 0.05) {
      r[static_cast<std::size_t>(m)] = static_cast<double>(s.snap.tick - s.rate_start_tick) / (now_s_ - s.rate_start_s);
    }
  }
  return r;
}

void Session::ReadSnapshots() {
  for (auto& sp : sides_) {
    Side& s = *sp;
    if (s.loop->ReadSnapshot(&s.snap)) s.have_snap = true;
    if (s.rate_start_s < 0) {
      s.rate_start_s = now_s_;
      s.rate_start_tick = s.snap.tick;
    }
    // Every tick since the last frame, oldest first (the evaluation times trials from these).
    s.ticks.clear();
    for (haptics::TickSample t; s.loop->ReadTickSample(&t);) s.ticks.push_back(t);
    if (s.snap.notice_count != s.seen_notices) {
      s.seen_notices = s.snap.notice_count;
      // A device that failed (the loop has zeroed its force and fallen back to the mouse) is said in the
      // view's banner and the Device panel; the other notices (a mode or parameters refused) by the modes.
      // kDeviceNotReady: a device asked for (the stylus given to this mechanism) that could not be used, e.g.
      // one that failed before the loop took it.
      if (s.snap.notice == haptics::Notice::kDeviceError || s.snap.notice == haptics::Notice::kDeadlineMisses ||
          s.snap.notice == haptics::Notice::kDeviceNotReady) {
        device_error_ = std::string(mech::ShortName(s.kind())) + ": " + s.snap.message;
        hooks_.device_failed(s.index);
      } else {
        s.notice = s.snap.message;
      }
    }
    SettleMode(s.index);
  }
}

void Session::FlushCommands(double now_s) {
  for (auto& sp : sides_) {
    Side& s = *sp;
    // The stylus moves to this loop only once the other loop has let go of it (one reader per device).
    const bool device_now = s.device_pending && !haptics::IsForceDevice(sides_[1 - s.index]->snap.device);
    // Parameters reach the loop at most every kParamsSendInterval: each kSetParams rebuilds the simulation on
    // the servo thread, and a slider would otherwise ask for it every frame. Not when the device changes with
    // them: the stylus must never run on the springs of the panel before their cap (LoopParams) is in force,
    // so mapping and parameters go first, in the same queue.
    if (s.params_pending && (device_now || now_s - s.params_sent_s >= kParamsSendInterval)) {
      if (stylus_found_) s.loop->Send(haptics::Command::SetMapping(haptics::DeviceKind::kStylus, StylusMapping(s)));
      s.loop->Send(haptics::Command::SetParams(LoopParams(s)));
      s.params_pending = false;
      s.params_sent_s = now_s;
    }
    if (device_now) {
      s.loop->Send(haptics::Command::SelectDevice(s.want_device));
      s.device_pending = false;
    }
  }
}

}  // namespace kinhaptics::gui
