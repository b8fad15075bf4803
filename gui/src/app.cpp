// The frame builder: snapshots in, commands out; input, script, maps, geometry and the overlays.
#include "app.h"

#include <imgui.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app_state.h"
#include "draw.h"
#include "mode_check.h"
#include "kinhaptics/mechanisms/fast_kinematics.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/scenes/results.h"
#include "kinhaptics/scenes/runner.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;
using engine::MechanismKind;

// Heights of the flat marks above the plane [m], in drawing order (the map image lies at z = 0).
constexpr double kGridZ = -0.002;
constexpr double kCurveZ = 0.0008;
constexpr double kMarkerZ = 0.0011;       // origin and target rings, under the trajectory
constexpr double kTrajectoryZ = 0.0016;
constexpr double kCursorZ = 0.0020;
constexpr double kSpringZ = kLinkZ + 2 * kLinkHeight + 0.004;
// Cursor radius at definer 1 [px]; it doubles at definer 0 (CONVENTIONS.md, cues).
constexpr double kCursorRadiusPx = 9.0;
// A press catches an end-effector when within this distance of it on the screen [px].
constexpr double kCatchRadiusPx = 40.0;
// Trajectory points closer than this to the previous one are not stored [m].
constexpr double kTrajectoryStep = 0.0015;
constexpr std::size_t kTrajectoryMax = 20000;
// A slider counts as resting this long after its last change [s] (the maps are then refined).
constexpr double kSliderRestSeconds = 0.3;
// Minimum time between two kSetParams to one loop [s] (each rebuilds the simulation on the servo thread).
constexpr double kParamsSendInterval = 0.2;
// Frame-build samples kept for the status file and the rates panel.
constexpr std::size_t kFrameTimesMax = 100000;
// Background of a refused mode change's text under the mechanism (the screenshot checker looks for it).
constexpr Rgba kRefusalBackground{0.70f, 0.33f, 0.04f, 0.94f};
// The case's marks: origin yellow, target pink (rings on the plane and their labels).
constexpr Rgba kOriginLabelColour{1.0f, 0.9f, 0.1f, 1.f};
constexpr Rgba kTargetLabelColour{1.0f, 0.45f, 0.75f, 1.f};

namespace {

Eigen::Vector3d At(const Eigen::Vector2d& p, double z) { return {p.x(), p.y(), z}; }

ImU32 ToImColour(const Rgba& c) {
  return IM_COL32(static_cast<int>(c.r * 255), static_cast<int>(c.g * 255), static_cast<int>(c.b * 255),
                  static_cast<int>(c.a * 255));
}

// Text with a one-pixel dark outline: readable over any colour of the view.
void OutlinedText(ImDrawList* dl, const ImVec2& at, ImU32 col, const char* text) {
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx != 0 || dy != 0) dl->AddText(ImVec2(at.x + static_cast<float>(dx), at.y + static_cast<float>(dy)), IM_COL32(8, 8, 10, 255), text);
    }
  }
  dl->AddText(at, col, text);
}

nlohmann::json ModeJson(bool serial, const engine::Mode& mode) {
  if (serial) return {{"posture", mode.posture}};
  return {{"working", {mode.working.s1, mode.working.s2}}, {"assembly", mode.assembly}};
}

}  // namespace

App::App(const AppOptions& options) : options_(options), eval_(std::make_unique<Evaluation>()) {
  std::snprintf(results_path_edit_.data(), results_path_edit_.size(), "%s", options_.results_path.c_str());
  std::snprintf(participant_edit_.data(), participant_edit_.size(), "%s", options_.participant.c_str());
  if (auto err = scenes::CheckResultsFile(options_.results_path)) results_error_ = *err;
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
  ApplyScene(scene);
  ResetView();
}

App::~App() {
  // The loops first: a loop's destructor zeroes its device's force, and the stylus (a member declared after
  // sides_) would be gone by the time sides_ is destroyed.
  for (auto& s : sides_) s->loop.reset();
  if (stylus_) stylus_->Close();
}

void App::ApplyScene(const scenes::Scene& scene) {
  EndTrialEarly("a scene was loaded");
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
    for (const scenes::StudyCase& c : scene_.cases) has_case |= (c.mechanism == MechanismKind::kSerial) == (m == kSerial);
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
  const mech::MapBox bs = mech::DefaultBox(sides_[kSerial]->params.serial);
  const mech::MapBox bf = mech::DefaultBox(sides_[kFiveBar]->params.fivebar);
  sides_[kSerial]->offset = {-kGap - bs.max_W.x(), -(bs.min_W.y() + bs.max_W.y()) / 2};
  sides_[kFiveBar]->offset = {kGap - bf.min_W.x(), -(bf.min_W.y() + bf.max_W.y()) / 2};
  StartLoops();
  current_case_ = scene_.cases.empty() ? -1 : 0;
  if (current_case_ >= 0) SelectCase(current_case_);
  eval_->running = false;
}

std::optional<std::string> App::ReconnectStylus() {
  if (!stylus_) return std::string("stylus: not probed (this run does not use OpenHaptics)");
  for (const auto& sp : sides_) {
    if (sp->snap.device == haptics::DeviceKind::kStylus && sp->snap.device_error == haptics::DeviceError::kNone) {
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

haptics::WorkspaceMapping App::StylusMapping(const Side& s) const {
  if (!stylus_found_) return haptics::WorkspaceMapping{};
  const mech::MapBox box = s.IsSerial() ? mech::DefaultBox(s.params.serial) : mech::DefaultBox(s.params.fivebar);
  return haptics::FitStylusMapping(box.min_W, box.max_W, stylus_->info());
}

engine::SimulationParams App::LoopParams(const Side& s) const {
  engine::SimulationParams p = s.params;
  // The current study case's obstacles, on its mechanism only.
  p.obstacles = engine::ObstacleSet{};
  if (current_case_ >= 0) {
    const scenes::StudyCase& c = scene_.cases[static_cast<std::size_t>(current_case_)];
    if ((c.mechanism == MechanismKind::kSerial) == s.IsSerial()) p.obstacles = scenes::CaseObstacles(c);
  }
  if (!stylus_found_ || s.index != stylus_side_) return p;
  const double cap = haptics::MaxSceneStiffness(StylusMapping(s), stylus_->info());
  if (p.coupler.stiffness > cap) {
    p.coupler.damping *= cap / p.coupler.stiffness;  // the same time constant B / K
    p.coupler.stiffness = cap;
  }
  p.friction_stiffness = std::min(p.friction_stiffness, cap);
  return p;
}

void App::StartLoops() {
  for (auto& sp : sides_) {
    Side& s = *sp;
    s.mouse = std::make_unique<haptics::MouseDevice>();
    haptics::ServoLoopConfig cfg;
    cfg.sim = LoopParams(s);
    cfg.stylus_mapping = StylusMapping(s);
    cfg.start_mode = s.mode;
    cfg.period = s.params.dt;
    cfg.force_feedback = force_feedback_;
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
    if (options_.start_servo_threads) {
      s.loop->Start(haply_here ? haptics::LoopClock::kDeviceScheduler : haptics::LoopClock::kOwnThread);
    }
  }
  if (stylus_found_) {
    sides_[stylus_side_]->loop->Send(haptics::Command::SelectDevice(haptics::DeviceKind::kStylus));
    sides_[stylus_side_]->want_device = haptics::DeviceKind::kStylus;
  }
}

void App::SendParams(int m) {
  Side& s = *sides_[m];
  s.params_pending = true;
  s.params_changed_s = last_now_s_;
}

bool App::SendMode(int m, const engine::Mode& mode) {
  Side& s = *sides_[m];
  // Checked against what the loop will have when the command arrives (a reset or parameters sent earlier in
  // this frame, by the panels or a script), so that the order of one frame's commands does not matter.
  const Eigen::Vector2d p_WE = s.mode_pending && s.reset_p_W ? *s.reset_p_W : s.snap.step.p_WE;
  if (auto why = WhyModeUnreachable(s.params, p_WE, mode)) {
    s.mode_refusal = ModeName(s.IsSerial(), mode) + " refused: " + *why;
    s.mode = s.snap.step.mode;
    s.mode_pending = false;
    return false;
  }
  PushUndo(m, true, "mode");
  if (s.params_pending) {
    // The parameters go first, as they were set first.
    if (stylus_found_) s.loop->Send(haptics::Command::SetMapping(haptics::DeviceKind::kStylus, StylusMapping(s)));
    s.loop->Send(haptics::Command::SetParams(LoopParams(s)));
    s.params_pending = false;
    s.params_sent_s = last_now_s_;
  }
  s.mode_refusal.clear();
  s.mode = mode;
  s.mode_pending = true;
  s.mode_sent_tick = s.snap.tick;
  s.loop->Send(haptics::Command::SetMode(mode));
  return true;
}

void App::SendReset(int m, const Eigen::Vector2d& p_W, const engine::Mode& mode) {
  Side& s = *sides_[m];
  s.mode_refusal.clear();
  s.mode = mode;
  s.mode_pending = true;
  s.mode_sent_tick = s.snap.tick;
  s.reset_p_W = p_W;
  s.loop->Send(haptics::Command::Reset(p_W, mode));
}

void App::SettleMode(int m) {
  Side& s = *sides_[m];
  // The loop drains its commands at the start of a tick and publishes after it: a snapshot two ticks past
  // the one seen at the send has the answer.
  constexpr std::uint64_t kAnswerTicks = 2;
  const engine::Mode& live = s.snap.step.mode;
  if (s.mode_pending) {
    if (s.snap.tick < s.mode_sent_tick + kAnswerTicks) return;
    s.mode_pending = false;
    s.reset_p_W.reset();
    if (!SameMode(s.IsSerial(), live, s.mode) && s.mode_refusal.empty()) {
      s.mode_refusal = ModeName(s.IsSerial(), s.mode) + " refused by the simulation" +
                       (s.notice.empty() ? std::string() : ": " + s.notice) + "; staying in " +
                       ModeName(s.IsSerial(), live);
    }
  }
  s.mode = live;  // never a mode the mechanism is not in (a dynamic drag may also change it)
}

void App::SelectCase(int index) {
  if (index < 0 || index >= static_cast<int>(scene_.cases.size())) return;
  EndTrialEarly("the case was changed or restarted");
  current_case_ = index;
  const scenes::StudyCase& c = scene_.cases[static_cast<std::size_t>(index)];
  const int m = c.mechanism == MechanismKind::kSerial ? kSerial : kFiveBar;
  shown_tab_ = m;  // the panel follows the chosen case
  // The case's obstacles go to its mechanism's loop (and leave the other's) before E is put on the origin.
  for (auto& sp : sides_) sp->loop->Send(haptics::Command::SetParams(LoopParams(*sp)));
  Side& s = *sides_[m];
  SendReset(m, c.p_WOrigin, c.start_mode);
  s.trajectory.clear();
  eval_->running = false;
}

bool App::LoadSceneFile(const std::string& path) {
  scenes::SceneResult r = scenes::LoadScene(path);
  if (auto* err = std::get_if<scenes::ParseError>(&r)) {
    scene_error_ = err->ToString();
    return false;
  }
  scene_error_.clear();
  ApplyScene(std::get<scenes::Scene>(r));
  return true;
}

Eigen::Vector2d App::ToWorld(int m, const Eigen::Vector2d& p_W) const { return p_W + sides_[m]->offset; }

int App::SideAt(const Eigen::Vector2d& p_world) const {
  // The plane is split at the middle between the two base frames' map boxes.
  return p_world.x() < 0 ? kSerial : kFiveBar;
}

double App::HoverDefiner(int m, const Eigen::Vector2d& p_W) const {
  const Side& s = *sides_[m];
  if (s.IsSerial()) {
    const auto q = mech::SolveInverse(s.params.serial, p_W, s.mode.posture);
    if (!q || !mech::WithinLimits(s.params.serial, *q)) return 0;
    return mech::ComputeDefiners(s.params.serial, *q).Get(s.params.rendering);
  }
  const auto c = mech::SolveInverse(s.params.fivebar, p_W, s.mode.working);
  if (!c || !mech::WithinLimits(s.params.fivebar, *c)) return 0;
  return mech::ComputeDefiners(s.params.fivebar, *c).Get(s.params.rendering);
}

void App::ResetView() {
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& sp : sides_) {
    const mech::MapBox b = sp->IsSerial() ? mech::DefaultBox(sp->params.serial) : mech::DefaultBox(sp->params.fivebar);
    lo = lo.cwiseMin(b.min_W + sp->offset);
    hi = hi.cwiseMax(b.max_W + sp->offset);
  }
  Camera c = DefaultCamera();
  c.target = At((lo + hi) / 2, 0);
  const ImGuiIO& io = ImGui::GetIO();
  const double view_w = std::max(100.0, io.DisplaySize.x - (show_panels_ ? panel_width_ : 0.0));
  const double aspect = view_w / std::max(100.0, static_cast<double>(io.DisplaySize.y));
  // Margins around the two map boxes: room for the mode labels under them and the legends in the corners.
  const double half_w = (hi.x() - lo.x()) / 2 * 1.15;
  const double half_h = (hi.y() - lo.y()) / 2 * std::sin(c.pitch) * 1.35;
  const double t = std::tan(c.fov_y / 2);
  c.distance = std::max(half_w / (t * aspect), half_h / t);
  default_camera_ = c;
  default_camera_size_ = {io.DisplaySize.x, io.DisplaySize.y};
  frame_.camera = c;
  camera_touched_ = false;
}

void App::SetScript(std::vector<ScriptStep> steps) {
  script_ = std::move(steps);
  script_pos_ = 0;
  step_start_s_ = -1;
}

std::array<double, 2> App::ServoRates() const {
  return {sides_[0]->snap.stats.rate_hz, sides_[1]->snap.stats.rate_hz};
}

void App::ReadSnapshots() {
  for (auto& sp : sides_) {
    Side& s = *sp;
    if (s.loop->ReadSnapshot(&s.snap)) s.have_snap = true;
    if (s.snap.notice_count != s.seen_notices) {
      s.seen_notices = s.snap.notice_count;
      // A device that failed (the loop has zeroed its force and fallen back to the mouse) is said in the
      // view's banner and the Device panel; the other notices (a mode or parameters refused) by the modes.
      // kDeviceNotReady: a device asked for (the stylus given to this mechanism) that could not be used, e.g.
      // one that failed before the loop took it.
      if (s.snap.notice == haptics::Notice::kDeviceError || s.snap.notice == haptics::Notice::kDeadlineMisses ||
          s.snap.notice == haptics::Notice::kDeviceNotReady) {
        device_error_ = std::string(s.IsSerial() ? "serial arm" : "five-bar") + ": " + s.snap.message;
        // A trial the device failed in measures the fault, not the person: dropped, not recorded.
        if (eval_->running && eval_->current.mechanism == s.index) {
          eval_->running = false;
          eval_->abandoned = "trial of " + eval_->current.case_name + " abandoned (not recorded): the device failed";
        }
      } else {
        s.notice = s.snap.message;
      }
    }
    SettleMode(s.index);
  }
}

void App::PushUndo(int m, bool is_mode, const std::string& field) {
  if (undoing_) return;
  // A drag of one slider is one change: consecutive changes of the same field within 1 s share one entry.
  constexpr double kSameChangeSeconds = 1.0;
  if (!undo_.empty() && undo_.back().mechanism == m && undo_.back().field == field &&
      last_now_s_ - undo_.back().time_s < kSameChangeSeconds) {
    undo_.back().time_s = last_now_s_;
    return;
  }
  constexpr std::size_t kUndoMax = 100;
  if (undo_.size() >= kUndoMax) undo_.erase(undo_.begin());
  const Side& s = *sides_[m];
  undo_.push_back({m, is_mode, field, s.params, s.mode, last_now_s_});
}

void App::Undo() {
  if (undo_.empty()) {
    undo_status_ = "nothing to undo";
    return;
  }
  const UndoEntry e = undo_.back();
  undo_.pop_back();
  Side& s = *sides_[e.mechanism];
  undoing_ = true;
  const std::string who = s.IsSerial() ? "serial arm" : "five-bar";
  if (e.is_mode) {
    undo_status_ = SendMode(e.mechanism, e.mode) ? "undone: " + who + " back to " + ModeName(s.IsSerial(), e.mode)
                                                 : "undo of the " + who + "'s mode refused: " + s.mode_refusal;
  } else {
    s.params = e.params;
    s.input_error.clear();
    SendParams(e.mechanism);
    undo_status_ = "undone: " + who + " " + e.field;
  }
  undoing_ = false;
}

void App::Key(char k) {
  if (k == 'r') ResetView();
  if (k == 'z') Undo();
  if (k == 'h') show_help_ = !show_help_;
  if (k == 'n') show_names_ = !show_names_;
  if (k == 'l') show_legend_ = !show_legend_;
  if (k == 't') show_trajectory_ = !show_trajectory_;
  if (k == 'c') {
    for (auto& s : sides_) s->trajectory.clear();
  }
}

void App::StepScript(double now_s) {
  while (script_pos_ < script_.size()) {
    const ScriptStep& st = script_[script_pos_];
    if (step_start_s_ < 0) {
      step_start_s_ = now_s;
      step_start_frame_ = frame_index_;
      move_from_W_ = pointer_.p_W;
    }
    const double elapsed = now_s - step_start_s_;
    bool done = true;
    switch (st.verb) {
      case ScriptVerb::kHover:
        pointer_ = {true, st.mechanism, st.p_W, false};
        caught_ = -1;
        break;
      case ScriptVerb::kCatch: {
        const Side& s = *sides_[st.mechanism];
        pointer_ = {true, st.mechanism, s.snap.step.p_WE, true};
        caught_ = st.mechanism;
        break;
      }
      case ScriptVerb::kMove: {
        if (pointer_.mechanism != st.mechanism) {
          pointer_.mechanism = st.mechanism;
          move_from_W_ = st.p_W;
        }
        const double a = st.seconds > 0 ? std::clamp(elapsed / st.seconds, 0.0, 1.0) : 1.0;
        pointer_.valid = true;
        pointer_.p_W = move_from_W_ + a * (st.p_W - move_from_W_);
        done = a >= 1.0;
        break;
      }
      case ScriptVerb::kRelease:
        pointer_.pressed = false;
        caught_ = -1;
        break;
      case ScriptVerb::kWait:
        done = elapsed >= st.seconds;
        break;
      case ScriptVerb::kFrames:
        done = frame_index_ - step_start_frame_ >= st.frames;
        break;
      case ScriptVerb::kKey:
        Key(st.text[0]);
        break;
      case ScriptVerb::kRotate:
        frame_.camera.Rotate(st.p_W.x(), st.p_W.y());
        camera_touched_ = true;
        break;
      case ScriptVerb::kZoom:
        frame_.camera.Zoom(st.zoom_steps);
        camera_touched_ = true;
        break;
      case ScriptVerb::kCase: {
        int found = -1;
        for (std::size_t i = 0; i < scene_.cases.size(); ++i) {
          const scenes::StudyCase& c = scene_.cases[i];
          const int cm = c.mechanism == MechanismKind::kSerial ? kSerial : kFiveBar;
          if (found < 0 && c.name == st.text && cm == st.mechanism) found = static_cast<int>(i);
        }
        if (found < 0) script_error_ = "script line " + std::to_string(st.line) + ": no case '" + st.text + "'";
        SelectCase(found);
        break;
      }
      case ScriptVerb::kMode: {
        engine::Mode mode = sides_[st.mechanism]->mode;
        if (st.mechanism == kSerial) {
          mode.posture = st.ints[0];
        } else {
          mode.working = {st.ints[0], st.ints[1]};
          if (st.ints.size() > 2) mode.assembly = st.ints[2];
        }
        SendMode(st.mechanism, mode);
        break;
      }
      case ScriptVerb::kLayer: {
        const bool on = st.value == "on";
        bool* target = st.text == "reachable" ? &layers_.reachable
                       : st.text == "index"   ? &layers_.index
                       : st.text == "singular" ? &layers_.singular
                       : st.text == "aspects" ? &layers_.aspects
                       : st.text == "limits"  ? &layers_.limits
                       : st.text == "ghosts"  ? &layers_.ghosts
                       : st.text == "legend"  ? &show_legend_
                       : st.text == "names"   ? &show_names_
                       : st.text == "cases"   ? &show_all_case_points_
                                              : nullptr;
        if (target != nullptr) {
          *target = on;
        } else {
          script_error_ = "script line " + std::to_string(st.line) + ": no layer '" + st.text + "'";
        }
        break;
      }
      case ScriptVerb::kPanels:
        // Order-independent within a frame: `open` lasts long enough for a tab asked for in the same frame.
        if (st.text == "open") open_all_frames_ = 3;
        if (st.text == "serial") shown_tab_ = kSerial;
        if (st.text == "fivebar") shown_tab_ = kFiveBar;
        if (st.text == "device") shown_tab_ = kTabDevice;
        if (st.text == "evaluation") shown_tab_ = kTabEvaluation;
        if (st.text == "view") shown_tab_ = kTabView;
        if (st.text == "tour") {
          if (step_start_frame_ == frame_index_) tour_ = Tour{true, 0, 0};
          done = !tour_.active;
        }
        break;
      case ScriptVerb::kLoad:
        LoadSceneFile(st.text);
        break;
      case ScriptVerb::kSet: {
        if (auto err = SetParameter(st.text, st.value, st.mechanism)) {
          script_error_ = "script line " + std::to_string(st.line) + ": " + *err;
        }
        break;
      }
    }
    if (!done) return;
    ++script_pos_;
    step_start_s_ = -1;
  }
}

void App::HandleMouse() {
  const ImGuiIO& io = ImGui::GetIO();
  const Viewport& vp = frame_.view;
  const Eigen::Vector2d mouse(io.MousePos.x, io.MousePos.y);
  const bool in_view = vp.Contains(mouse) && !io.WantCaptureMouse;
  const Eigen::Vector2d delta = mouse - last_mouse_px_;
  last_mouse_px_ = mouse;
  mouse_in_view_ = in_view;
  if (!ScriptDone() || !options_.use_mouse) return;  // a script owns the pointer while it runs

  if (in_view && io.MouseClicked[1]) rotating_ = true;
  if (in_view && io.MouseClicked[2]) zooming_ = true;
  if (!io.MouseDown[1]) rotating_ = false;
  if (!io.MouseDown[2]) zooming_ = false;
  if (rotating_) frame_.camera.Rotate(delta.x(), delta.y());
  if (zooming_) frame_.camera.Zoom(-delta.y() * 0.05);
  if (in_view && io.MouseWheel != 0) frame_.camera.Zoom(io.MouseWheel);
  camera_touched_ = camera_touched_ || (rotating_ && delta.squaredNorm() > 0) || (zooming_ && delta.y() != 0) ||
                    (in_view && io.MouseWheel != 0);

  const auto hit = (in_view || caught_ >= 0) ? frame_.camera.PickPlane(vp, mouse) : std::nullopt;
  if (!hit) {
    pointer_.valid = false;
    if (!io.MouseDown[0]) caught_ = -1;
    pointer_.pressed = caught_ >= 0;
    return;
  }
  const int side = caught_ >= 0 ? caught_ : SideAt(*hit);
  pointer_.valid = true;
  pointer_.mechanism = side;
  pointer_.p_W = *hit - sides_[side]->offset;
  if (in_view && io.MouseClicked[0]) {
    // Catch the end-effector under the pointer (within kCatchRadiusPx on the screen).
    const auto e_px = frame_.camera.Project(vp, At(ToWorld(side, sides_[side]->snap.step.p_WE), 0));
    if (e_px && (*e_px - mouse).norm() <= kCatchRadiusPx) caught_ = side;
  }
  if (!io.MouseDown[0]) caught_ = -1;
  pointer_.pressed = caught_ >= 0;
}

void App::HandleKeys() {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureKeyboard) return;
  // Dear ImGui 1.86 indexes KeysDown by the backend's key codes; GLFW's letter codes are their ASCII capitals.
  if (ImGui::IsKeyPressed('Z') && io.KeyCtrl) {
    Key('z');
    return;
  }
  if (ImGui::IsKeyPressed('R') || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Home))) Key('r');
  if (ImGui::IsKeyPressed('T')) Key('t');
  if (ImGui::IsKeyPressed('C')) Key('c');
  if (ImGui::IsKeyPressed('L')) Key('l');
  if (ImGui::IsKeyPressed('N')) Key('n');
  // F1 (GLFW_KEY_F1 = 290 in the backend's key codes) or '?' toggles the help; Escape closes it.
  constexpr int kGlfwKeyF1 = 290;
  bool question = false;
  for (int i = 0; i < io.InputQueueCharacters.Size; ++i) question |= io.InputQueueCharacters[i] == '?';
  if (ImGui::IsKeyPressed(kGlfwKeyF1) || question) Key('h');
  if (show_help_ && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) show_help_ = false;
}

void App::UpdatePointerDevice() {
  // The pointer drives the mouse device of the mechanism it is over; the other one is released.
  for (auto& sp : sides_) {
    Side& s = *sp;
    const bool here = pointer_.valid && pointer_.mechanism == s.index;
    const bool held = here && caught_ == s.index && pointer_.pressed;
    if (here) {
      s.mouse->SetCursor(pointer_.p_W, held);
    } else if (s.snap.engaged && s.snap.device == haptics::DeviceKind::kMouse) {
      s.mouse->SetCursor(s.snap.p_WProxy, false);
    }
  }
}

void App::UpdateTrajectories() {
  for (auto& sp : sides_) {
    Side& s = *sp;
    if (!s.snap.engaged) continue;
    const Eigen::Vector2d p = s.snap.step.p_WE;
    if (!s.trajectory.empty() && (s.trajectory.back().p_W - p).norm() < kTrajectoryStep) continue;
    if (s.trajectory.size() >= kTrajectoryMax) s.trajectory.erase(s.trajectory.begin());
    s.trajectory.push_back({p, s.snap.step.definer});
  }
}

void App::UpdateEvaluation() {
  Evaluation& ev = *eval_;
  if (current_case_ < 0) return;
  const scenes::StudyCase& c = scene_.cases[static_cast<std::size_t>(current_case_)];
  const int m = c.mechanism == MechanismKind::kSerial ? kSerial : kFiveBar;
  const Side& s = *sides_[m];
  const haptics::Snapshot& snap = s.snap;
  const Eigen::Vector2d p = snap.step.p_WE;
  if (!ev.running) {
    if (snap.engaged && (p - c.p_WOrigin).norm() <= c.catch_radius) {
      ev.running = true;
      ev.abandoned.clear();
      ev.start_time = snap.step.time;
      ev.last_p = p;
      ev.current = Trial{};
      ev.current.case_name = c.name;
      ev.current.mechanism = m;
      ev.current.device = snap.device;
      ev.current.force_feedback = snap.force_feedback;
      ev.current.behaviour = s.params.behaviour;
      UpdateCompareTrial(s, CompareTrialStep::kStart);
    }
    return;
  }
  Trial& t = ev.current;
  const double frame_dt = std::max(0.0, snap.step.time - ev.start_time - t.time_s);
  t.time_s = snap.step.time - ev.start_time;
  const double force_error = (snap.f_D_sent - snap.f_D_command).norm();
  t.force_error_max_n = std::max(t.force_error_max_n, force_error);
  if (force_error > scenes::kForceClipFraction * snap.friction_fit.c_rendered) t.force_clipped_s += frame_dt;
  t.index_min = std::min(t.index_min, snap.step.definer);
  t.index_max = std::max(t.index_max, snap.step.definer);
  t.path_length_m += (p - ev.last_p).norm();
  t.force_max_n = std::max(t.force_max_n, snap.f_D_sent.norm());
  const bool contact = snap.step.obstacle_contact >= 0;
  if (contact && !t.in_contact) ++t.obstacle_contacts;
  t.in_contact = contact;
  t.obstacle_penetration_max_m = std::max(t.obstacle_penetration_max_m, snap.step.obstacle_penetration);
  ev.last_p = p;
  if (t.obstacle_penetration_max_m > scenes::kObstacleTolerance) {
    RecordTrial(t);  // E went into an obstacle: recorded as not reached
    ev.running = false;
  } else if ((p - c.p_WTarget).norm() <= c.catch_radius) {
    t.reached = true;
    RecordTrial(t);
    UpdateCompareTrial(s, CompareTrialStep::kEnd);
    ev.running = false;
  } else if (!snap.engaged) {
    RecordTrial(t);  // let go before the target: recorded as not reached
    UpdateCompareTrial(s, CompareTrialStep::kEnd);
    ev.running = false;
  } else {
    UpdateCompareTrial(s, CompareTrialStep::kUpdate);
  }
}

std::optional<std::string> App::SetResultsPath(const std::string& path) {
  if (auto err = scenes::CheckResultsFile(path)) {
    results_error_ = *err + " (still writing to " + options_.results_path + ")";
    return results_error_;
  }
  options_.results_path = path;
  results_error_.clear();
  return std::nullopt;
}

void App::EndTrialEarly(const char* why) {
  Evaluation& ev = *eval_;
  if (!ev.running) return;
  ev.running = false;
  Trial t = ev.current;
  t.reached = false;
  RecordTrial(t);
  ++ev.abandoned_count;
  ev.abandoned = "trial of " + t.case_name + " ended before its target: " + why + " (recorded as not reached)";
}

void App::RecordTrial(const Trial& t) {
  eval_->trials.push_back(t);
  scenes::TrialResult r;
  r.timestamp = scenes::UtcTimestamp();
  r.participant = options_.participant;
  r.scene = scene_.path;
  r.case_name = t.case_name;
  r.mechanism = t.mechanism == kSerial ? "serial" : "fivebar";
  r.device = std::string(haptics::ToString(t.device));
  r.force_feedback = t.force_feedback;
  r.behaviour = std::string(engine::ToString(t.behaviour));
  r.reached = t.reached;
  r.time_s = t.time_s;
  r.index_min = t.index_min;
  r.index_max = t.index_max;
  r.path_length_m = t.path_length_m;
  r.force_max_n = t.force_max_n;
  r.obstacle_contacts = t.obstacle_contacts;
  r.obstacle_penetration_max_m = t.obstacle_penetration_max_m;
  r.force_clipped_s = t.force_clipped_s;
  r.force_error_max_n = t.force_error_max_n;
  if (auto err = scenes::AppendResult(options_.results_path, r)) {
    results_error_ = *err;
  } else {
    results_error_.clear();  // written: an older complaint (a refused path) is stale now
  }
}

void App::UpdateMaps(double now_s) {
  for (auto& sp : sides_) {
    Side& s = *sp;
    const int mode = layers_.shown_mode >= 0 ? std::min(layers_.shown_mode, s.IsSerial() ? 1 : 3) : s.ModeIndex();
    const bool dragging = now_s - s.params_changed_s < kSliderRestSeconds;
    s.maps.Update(s.params, dragging ? kMapCellsDragging : kMapCells, mode, s.params.rendering, layers_, s.offset,
                  &frame_.maps[static_cast<std::size_t>(s.index)]);
  }
}

void App::FlushCommands(double now_s) {
  for (auto& sp : sides_) {
    Side& s = *sp;
    // The stylus moves to this loop only once the other loop has let go of it (one reader per device).
    const bool device_now =
        s.device_pending && sides_[1 - s.index]->snap.device != haptics::DeviceKind::kStylus;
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

void App::BuildGeometry() {
  frame_.opaque.Clear();
  frame_.overlay.Clear();
  frame_.transparent.Clear();
  const Viewport& vp = frame_.view;
  const double mpp = frame_.camera.MetresPerPixel(vp, frame_.camera.target);

  // Ground grid around both mechanisms.
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& sp : sides_) {
    lo = lo.cwiseMin(frame_.maps[static_cast<std::size_t>(sp->index)].lo);
    hi = hi.cwiseMax(frame_.maps[static_cast<std::size_t>(sp->index)].hi);
  }
  lo -= Eigen::Vector2d(0.1, 0.1);
  hi += Eigen::Vector2d(0.1, 0.1);
  DrawGrid(frame_.opaque, lo, hi, 0.05, std::max(0.0008, 1.0 * mpp), kGridZ, {0.26f, 0.27f, 0.30f, 1.f});
  grid_lo_ = lo;

  for (const auto& sp : sides_) {
    const Side& s = *sp;
    const int mode = layers_.shown_mode >= 0 ? std::min(layers_.shown_mode, s.IsSerial() ? 1 : 3) : s.ModeIndex();
    s.maps.AddCurves(frame_.overlay, layers_, mode, s.offset, std::max(0.0012, 2.0 * mpp), kCurveZ);
    const engine::StepOutput& st = s.snap.step;
    if (s.IsSerial()) {
      DrawSerialArm(frame_.opaque, s.snap.params.serial, st.q, s.offset, kSerialLinkColour);
    } else {
      mech::FiveBarConfig c{st.q.x(), st.q.y(), st.theta3, st.theta4};
      const mech::FiveBar& fb = s.snap.params.fivebar;  // the geometry in force in the loop (q belongs to it)
      DrawFiveBar(frame_.opaque, fb, c, s.offset, kFiveBarLinkColour);
      if (layers_.ghosts) {
        // The other assembly mode at the same actuated angles, and the other working modes at the same E.
        const auto direct = mech::SolveDirectBoth(fb, st.q);
        for (const auto& d : direct) {
          if (d && mech::AssemblyMode(*d) != mech::AssemblyMode(c)) {
            DrawFiveBarGhost(frame_.transparent, fb, *d, s.offset, 0.003, kLinkZ,
                             FromLegend(scenes::FindLegendEntry("assembly_ghost")->colour, 0.55f));
          }
        }
        const auto inverse = mech::SolveInverseAll(fb, st.p_WE);
        for (std::size_t i = 0; i < inverse.size(); ++i) {
          if (inverse[i] && static_cast<int>(i) != mech::WorkingModeIndex(mech::GetWorkingMode(c))) {
            DrawFiveBarGhost(frame_.transparent, fb, *inverse[i], s.offset, 0.0025, kLinkZ,
                             FromLegend(scenes::FindLegendEntry("working_ghost")->colour, 0.35f));
          }
        }
      }
    }
    DrawCompareGhost(s);
    // Trajectory in the cue colours.
    if (show_trajectory_ && s.trajectory.size() >= 2) {
      static thread_local std::vector<Eigen::Vector2d> pts;
      static thread_local std::vector<Rgba> cols;
      pts.clear();
      cols.clear();
      for (const TrajectoryPoint& t : s.trajectory) {
        pts.push_back(s.offset + t.p_W);
        cols.push_back(DefinerColour(t.definer));
      }
      const double w = std::max(0.002, 4.0 * mpp);
      // A dark rim 2.5 px each side: the green trajectory reads over the green map, the red over the red.
      frame_.overlay.AddRibbon(pts, w + 5 * mpp, kTrajectoryZ - 0.0002, {0.05f, 0.05f, 0.06f, 1.f});
      frame_.overlay.AddRibbon(pts, w, kTrajectoryZ, {}, cols);
    }
    // The spring where the proxy and E separate (a stop, a boundary, the kinematic clamp).
    const Eigen::Vector2d gap = s.snap.p_WProxy - st.p_WE;
    if (s.snap.engaged && gap.norm() > 0.002) {
      frame_.opaque.AddSpring(s.offset + st.p_WE, s.offset + s.snap.p_WProxy, 0.008, std::max(0.0015, 3 * mpp),
                              kSpringZ, {0.95f, 0.95f, 0.95f, 1.f});
    }
  }
  // Every case's origin and target, thin and dim, when asked for (the paper shows them at once).
  if (show_all_case_points_) {
    for (std::size_t i = 0; i < scene_.cases.size(); ++i) {
      if (static_cast<int>(i) == current_case_) continue;
      const scenes::StudyCase& c = scene_.cases[i];
      const int m = c.mechanism == MechanismKind::kSerial ? kSerial : kFiveBar;
      const double r = std::max(0.6 * c.catch_radius, 4 * mpp);
      Rgba o = kOriginLabelColour, t = kTargetLabelColour;
      o.r *= 0.7f, o.g *= 0.7f, o.b *= 0.7f, t.r *= 0.7f, t.g *= 0.7f, t.b *= 0.7f;
      frame_.overlay.AddDisc(ToWorld(m, c.p_WOrigin), r, kMarkerZ, o, 0.5 * r);
      frame_.overlay.AddDisc(ToWorld(m, c.p_WTarget), r, kMarkerZ, t, 0.5 * r);
    }
  }
  // Origin (yellow) and target (pink) of the current study case.
  if (current_case_ >= 0) {
    const scenes::StudyCase& c = scene_.cases[static_cast<std::size_t>(current_case_)];
    const int m = c.mechanism == MechanismKind::kSerial ? kSerial : kFiveBar;
    const double r = std::max(c.catch_radius, 5 * mpp);
    frame_.overlay.AddDisc(ToWorld(m, c.p_WOrigin), r, kMarkerZ, kOriginLabelColour, 0.6 * r);
    frame_.overlay.AddDisc(ToWorld(m, c.p_WTarget), r, kMarkerZ, kTargetLabelColour, 0.6 * r);
    const int contact = sides_[static_cast<std::size_t>(m)]->snap.step.obstacle_contact;
    for (std::size_t i = 0; i < c.obstacles.size(); ++i) {
      const scenes::Obstacle& o = c.obstacles[i];
      frame_.transparent.AddCylinder(ToWorld(m, o.p_WC), o.radius, 0, 0.006, {0.55f, 0.55f, 0.6f, 0.45f}, 48);
      // A blocked contact: the rim lights up (E or a link is held on it).
      if (static_cast<int>(i) == contact) {
        const double w = std::max(0.004, 6 * mpp);
        frame_.overlay.AddDisc(ToWorld(m, o.p_WC), o.radius + 0.5 * w, kMarkerZ, {1.0f, 0.6f, 0.0f, 1.f}, o.radius - 0.5 * w, 96);
      }
    }
  }
}

void App::BuildCursor() {
  cursor_ = CursorView{};
  int m = caught_ >= 0 ? caught_ : pointer_.mechanism;
  bool stylus = false;
  for (const auto& sp : sides_) {
    // A stylus drives its mechanism's cursor (its button catches, in the servo loop).
    if (caught_ < 0 && sp->snap.device == haptics::DeviceKind::kStylus) {
      m = sp->index;
      stylus = true;
    }
  }
  if (m < 0 || (!pointer_.valid && caught_ < 0 && !stylus)) return;
  const Side& s = *sides_[m];
  cursor_.mechanism = m;
  cursor_.caught = (caught_ >= 0 || stylus) && s.snap.engaged;
  if (cursor_.caught) {
    cursor_.p_W = s.snap.p_WProxy;  // the displayed proxy (it lags where the mouse's friction is high)
    cursor_.definer = s.snap.step.definer;
  } else {
    cursor_.p_W = stylus ? s.snap.p_WProxy : pointer_.p_W;
    cursor_.definer = HoverDefiner(m, cursor_.p_W);
  }
  const auto px = frame_.camera.Project(frame_.view, At(ToWorld(m, cursor_.p_W), kCursorZ));
  if (!px || !frame_.view.Contains(*px)) return;
  cursor_.visible = true;
  cursor_.px = *px;
  cursor_.radius_px = kCursorRadiusPx * (1.0 + (1.0 - std::clamp(cursor_.definer, 0.0, 1.0)));
  cursor_.colour = DefinerColour(cursor_.definer);
  // Over the view (not over a panel), the drawn cursor replaces the system pointer. ImGui resets the cursor
  // to the arrow every frame, and its GLFW backend hides the pointer for "None" at the next NewFrame (main.cpp
  // reports the window's actual pointer mode next to screenshots). A script's pointer stands for the mouse.
  const bool scripted = !options_.use_mouse || !ScriptDone();
  if (!stylus && (scripted ? pointer_.valid : mouse_in_view_)) {
    ImGui::SetMouseCursor(ImGuiMouseCursor_None);
    cursor_.hides_system_pointer = true;
  }
}

void App::DrawOverlays() {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const Viewport& vp = frame_.view;
  dl->PushClipRect(ImVec2(static_cast<float>(vp.x), static_cast<float>(vp.y)),
                   ImVec2(static_cast<float>(vp.x + vp.width), static_cast<float>(vp.y + vp.height)));
  // Labels under each mechanism's map.
  const char* names[2] = {"Serial RR arm", "Five-bar"};
  for (const auto& sp : sides_) {
    const PlaneImage& img = frame_.maps[static_cast<std::size_t>(sp->index)];
    const auto px = frame_.camera.Project(vp, At({(img.lo.x() + img.hi.x()) / 2, img.lo.y()}, 0));
    if (px) {
      // The live mode (the panel shows the same one), and under it why a mode change was refused.
      const std::string label = std::string(names[sp->index]) + "  -  " + ModeName(sp->IsSerial(), sp->snap.step.mode);
      const ImVec2 size = ImGui::CalcTextSize(label.c_str());
      const ImVec2 at(static_cast<float>(px->x()) - size.x / 2, static_cast<float>(px->y()) + 6);
      dl->AddText(at, IM_COL32(220, 220, 225, 255), label.c_str());
      if (!sp->mode_refusal.empty()) {
        const float wrap = static_cast<float>(vp.width) / 2 - 20;
        const ImVec2 rs = ImGui::CalcTextSize(sp->mode_refusal.c_str(), nullptr, false, wrap);
        const ImVec2 ra(std::max(static_cast<float>(vp.x) + 4, static_cast<float>(px->x()) - rs.x / 2),
                        at.y + size.y + 6);
        dl->AddRectFilled(ImVec2(ra.x - 6, ra.y - 3), ImVec2(ra.x + rs.x + 6, ra.y + rs.y + 3),
                          ToImColour(kRefusalBackground), 4.f);
        dl->AddText(nullptr, 0.f, ra, IM_COL32(255, 255, 255, 255), sp->mode_refusal.c_str(), nullptr, wrap);
      }
    }
  }
  for (const auto& sp : sides_) DrawCompareLabel(*sp, dl);
  // The cursor: a disc in the cue colour, 1x to 2x, with a dark rim so that it reads over any layer.
  if (cursor_.visible) {
    const ImVec2 c(static_cast<float>(cursor_.px.x()), static_cast<float>(cursor_.px.y()));
    const float r = static_cast<float>(cursor_.radius_px);
    dl->AddCircleFilled(c, r + 2.5f, IM_COL32(10, 10, 12, 255), 40);
    dl->AddCircleFilled(c, r, ToImColour(cursor_.colour), 40);
  }
  // Origin and target labels, over everything in the view (obstacles, links, the cursor): outlined text on
  // the far side of each point from the other one, with a leader line back to the point.
  case_labels_.clear();
  if (current_case_ >= 0) {
    const scenes::StudyCase& c = scene_.cases[static_cast<std::size_t>(current_case_)];
    const int m = c.mechanism == MechanismKind::kSerial ? kSerial : kFiveBar;
    const auto po = frame_.camera.Project(vp, At(ToWorld(m, c.p_WOrigin), kMarkerZ));
    const auto pt = frame_.camera.Project(vp, At(ToWorld(m, c.p_WTarget), kMarkerZ));
    if (po && pt) {
      const Eigen::Vector2d d = (*pt - *po).norm() > 1 ? Eigen::Vector2d((*pt - *po).normalized()) : Eigen::Vector2d(1, 0);
      auto label = [&](const Eigen::Vector2d& at, const Eigen::Vector2d& dir, const Rgba& col, const char* text) {
        const ImVec2 size = ImGui::CalcTextSize(text);
        const Eigen::Vector2d centre = at + dir * (24 + size.x / 2);
        const ImVec2 a(static_cast<float>(centre.x()) - size.x / 2, static_cast<float>(centre.y()) - size.y / 2);
        const ImVec2 from(static_cast<float>(at.x() + dir.x() * 8), static_cast<float>(at.y() + dir.y() * 8));
        const ImVec2 to(static_cast<float>(centre.x() - dir.x() * (size.x / 2 + 2)),
                        static_cast<float>(centre.y() - dir.y() * (size.y / 2 + 2)));
        dl->AddLine(from, to, IM_COL32(10, 10, 12, 255), 4.f);
        dl->AddLine(from, to, ToImColour(col), 1.5f);
        OutlinedText(dl, a, ToImColour(col), text);
        case_labels_.push_back({text, {a.x - 2.0, a.y - 2.0, a.x + size.x + 2.0, a.y + size.y + 2.0}, col});
      };
      label(*po, -d, kOriginLabelColour, "origin");
      label(*pt, d, kTargetLabelColour, "target");
    }
  }
  if (show_all_case_points_) {
    for (std::size_t i = 0; i < scene_.cases.size(); ++i) {
      if (static_cast<int>(i) == current_case_) continue;
      const scenes::StudyCase& c = scene_.cases[i];
      const int m = c.mechanism == MechanismKind::kSerial ? kSerial : kFiveBar;
      for (int end = 0; end < 2; ++end) {
        const auto p = frame_.camera.Project(vp, At(ToWorld(m, end == 0 ? c.p_WOrigin : c.p_WTarget), kMarkerZ));
        if (!p) continue;
        const std::string text = c.name + (end == 0 ? " o" : " t");
        OutlinedText(dl, ImVec2(static_cast<float>(p->x()) + 8, static_cast<float>(p->y()) - 6),
                     ToImColour(end == 0 ? kOriginLabelColour : kTargetLabelColour), text.c_str());
      }
    }
  }
  // Errors on screen, in banners at the top of the view: the scene loader's line, a device that failed.
  float banner_y = static_cast<float>(vp.y) + 10;
  auto banner = [&](const std::string& text) {
    const ImVec2 size = ImGui::CalcTextSize(text.c_str());
    const ImVec2 a(static_cast<float>(vp.x) + 10, banner_y);
    dl->AddRectFilled(a, ImVec2(a.x + size.x + 16, a.y + size.y + 12), IM_COL32(150, 20, 25, 235), 4.f);
    dl->AddText(ImVec2(a.x + 8, a.y + 6), IM_COL32(255, 255, 255, 255), text.c_str());
    banner_y += size.y + 18;
  };
  if (!scene_error_.empty()) {
    banner("Scene not loaded: " + scene_error_ + "  (still showing " +
           (scene_.path == "<default>" ? std::string("the default scene") : scene_.path) + ")");
  }
  if (!device_error_.empty()) banner("Device: " + device_error_);
  dl->PopClipRect();
}

void App::BuildFrame(double now_s) {
  const auto t0 = std::chrono::steady_clock::now();
  const ImGuiIO& io = ImGui::GetIO();
  const double dt = now_s - last_now_s_;
  if (frame_index_ > 0 && dt > 0) graphics_rate_hz_ = 0.9 * graphics_rate_hz_ + 0.1 / dt;
  last_now_s_ = now_s;
  frame_.view = {0, 0, std::max(64.0, io.DisplaySize.x - (show_panels_ ? panel_width_ : 0.0)),
                 std::max(64.0, static_cast<double>(io.DisplaySize.y))};

  // The start view is the reset view: made (again) for the display size the frames actually have (the
  // constructor runs before the first frame knows it), unless the user has moved the camera since.
  if (default_camera_size_ != Eigen::Vector2d(io.DisplaySize.x, io.DisplaySize.y)) {
    const Camera kept = frame_.camera;
    const bool touched = camera_touched_;
    ResetView();
    if (touched) {
      frame_.camera = kept;
      camera_touched_ = true;
    }
  }
  ReadSnapshots();
  StepScript(now_s);
  HandleMouse();
  HandleKeys();
  UpdatePointerDevice();
  UpdateTrajectories();
  UpdateEvaluation();
  UpdateMaps(now_s);
  BuildGeometry();
  BuildCursor();
  DrawOverlays();
  DrawLegends();
  DrawNames();
  if (show_panels_) DrawPanels();
  DrawHelp();
  FlushCommands(now_s);
  ++frame_index_;

  const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (frame_build_times_.size() < kFrameTimesMax) frame_build_times_.push_back(build);
}

std::vector<std::string> App::VisibleErrors() const {
  std::vector<std::string> out;
  if (!scene_error_.empty()) out.push_back(scene_error_);
  if (!script_error_.empty()) out.push_back(script_error_);
  if (!results_error_.empty()) out.push_back(results_error_);
  if (!device_error_.empty()) out.push_back(device_error_);
  for (const auto& sp : sides_) {
    if (!sp->input_error.empty()) out.push_back(sp->input_error);
    if (!sp->mode_refusal.empty()) out.push_back(sp->mode_refusal);
  }
  return out;
}

std::string App::StatusJson() const {
  using nlohmann::json;
  auto rgb = [](const Rgba& c) {
    return json::array({std::lround(c.r * 255), std::lround(c.g * 255), std::lround(c.b * 255)});
  };
  json j;
  j["frames"] = frame_index_;
  j["scene"] = scene_.path;
  j["case"] = current_case_ >= 0 ? scene_.cases[static_cast<std::size_t>(current_case_)].name : "";
  j["case_mechanism"] = current_case_ >= 0 ? std::string(engine::ToString(scene_.cases[static_cast<std::size_t>(current_case_)].mechanism)) : "";
  {
    json st = {{"found", stylus_found_}, {"status", stylus_status_}};
    if (stylus_found_) {
      const Side& s = *sides_[stylus_side_];
      const haptics::WorkspaceMapping map = StylusMapping(s);
      st["side"] = stylus_side_ == kSerial ? "serial" : "fivebar";
      st["scale"] = map.scale;
      st["offset_W"] = {map.offset_W.x(), map.offset_W.y()};
      st["max_scene_stiffness"] = haptics::MaxSceneStiffness(map, stylus_->info());
      st["loop_device"] = std::string(haptics::ToString(s.snap.device));
      st["loop_coupler_stiffness"] = s.snap.params.coupler.stiffness;
      st["loop_friction_stiffness"] = s.snap.params.friction_stiffness;
      st["p_WProxy"] = {s.snap.p_WProxy.x(), s.snap.p_WProxy.y()};
      st["f_D_sent"] = {s.snap.f_D_sent.x(), s.snap.f_D_sent.y(), s.snap.f_D_sent.z()};
    }
    j["stylus"] = st;
  }
  j["results_path"] = options_.results_path;
  j["participant"] = options_.participant;
  j["trials_recorded"] = eval_->trials.size();
  j["trial_abandoned"] = eval_->abandoned;
  j["trials_abandoned"] = eval_->abandoned_count;
  j["refusal_rgb"] = rgb(kRefusalBackground);
  j["help_shown"] = show_help_;
  j["undo_depth"] = undo_.size();
  j["undo_status"] = undo_status_;
  j["names_shown"] = show_names_;
  j["all_case_points"] = show_all_case_points_;
  {
    json labels = json::array();
    for (const CaseLabel& l : case_labels_) labels.push_back({{"text", l.text}, {"rect", l.rect}, {"rgb", rgb(l.colour)}});
    j["case_labels"] = labels;
  }
  j["camera"] = {{"distance", frame_.camera.distance}, {"yaw", frame_.camera.yaw}, {"pitch", frame_.camera.pitch},
                 {"touched", camera_touched_}};
  j["view"] = {{"x", frame_.view.x}, {"y", frame_.view.y}, {"width", frame_.view.width}, {"height", frame_.view.height}};
  j["link_top_colour"] = {{"serial", rgb(Shaded(kSerialLinkColour, {0, 0, 1}))},
                          {"fivebar", rgb(Shaded(kFiveBarLinkColour, {0, 0, 1}))}};
  j["cursor"] = {{"visible", cursor_.visible},
                 {"mechanism", cursor_.mechanism == kSerial ? "serial" : cursor_.mechanism == kFiveBar ? "fivebar" : ""},
                 {"caught", cursor_.caught},
                 {"hides_system_pointer", cursor_.hides_system_pointer},
                 {"px", {cursor_.px.x(), cursor_.px.y()}},
                 {"radius_px", cursor_.radius_px},
                 {"base_radius_px", kCursorRadiusPx},
                 {"definer", cursor_.definer},
                 {"rgb", rgb(cursor_.colour)}};
  json traj = json::object();
  for (const auto& sp : sides_) {
    json pts = json::array();
    const std::size_t n = sp->trajectory.size();
    const std::size_t step = std::max<std::size_t>(1, n / 60);
    // Samples at the middle of a segment, in the colour the ribbon gives that segment (its end point's).
    for (std::size_t i = 0; show_trajectory_ && i + 1 < n; i += step) {
      const TrajectoryPoint& a = sp->trajectory[i];
      const TrajectoryPoint& b = sp->trajectory[i + 1];
      const auto px = frame_.camera.Project(frame_.view, At(ToWorld(sp->index, (a.p_W + b.p_W) / 2), kTrajectoryZ));
      if (!px) continue;
      pts.push_back({{"px", {px->x(), px->y()}}, {"definer", b.definer}, {"rgb", rgb(DefinerColour(b.definer))}});
    }
    traj[sp->index == kSerial ? "serial" : "fivebar"] = pts;
  }
  j["trajectory"] = traj;
  json mechs = json::object();
  for (const auto& sp : sides_) {
    const auto e = frame_.camera.Project(frame_.view, At(ToWorld(sp->index, sp->snap.step.p_WE), 0));
    const auto b = frame_.camera.Project(frame_.view, At(sp->offset, 0));
    mechs[sp->index == kSerial ? "serial" : "fivebar"] = {
        {"p_WE", {sp->snap.step.p_WE.x(), sp->snap.step.p_WE.y()}},
        {"e_px", e ? json::array({e->x(), e->y()}) : json()},
        {"base_px", b ? json::array({b->x(), b->y()}) : json()},
        {"definer", sp->snap.step.definer},
        {"lengths", sp->IsSerial() ? json::array({sp->params.serial.l1, sp->params.serial.l2})
                                   : json::array({sp->params.fivebar.l0, sp->params.fivebar.l1, sp->params.fivebar.l2,
                                                  sp->params.fivebar.l3, sp->params.fivebar.l4})},
        {"has_limits", (sp->IsSerial() ? sp->params.serial.limits : sp->params.fivebar.limits)[0].enabled ||
                           (sp->IsSerial() ? sp->params.serial.limits : sp->params.fivebar.limits)[1].enabled},
        {"mode_selected", ModeJson(sp->IsSerial(), sp->mode)},
        {"mode_live", ModeJson(sp->IsSerial(), sp->snap.step.mode)},
        {"mode_refusal", sp->mode_refusal},
        {"map_recomputes", sp->maps.recomputes()},
        {"servo_rate_hz", sp->snap.stats.rate_hz},
        {"servo_ticks", sp->snap.stats.ticks},
        {"compare", CompareStatus(*sp)}};
  }
  j["mechanisms"] = mechs;
  j["errors"] = VisibleErrors();
  {
    json legend = json::object(), rects = json::object();
    for (const auto& sp : sides_) {
      json names = json::array(), entries = json::array();
      for (const scenes::LegendEntry* e : LegendShown(sp->index)) {
        if (names.empty() || names.back() != e->layer) names.push_back(std::string(e->layer));
        entries.push_back(std::string(e->key));
      }
      const char* key = sp->IsSerial() ? "serial" : "fivebar";
      legend[key] = show_legend_ ? names : json::array();
      rects[key] = {{"rect", legend_rect_[static_cast<std::size_t>(sp->index)]}, {"entries", show_legend_ ? entries : json::array()}};
    }
    j["legend"] = legend;
    j["legend_boxes"] = rects;
    j["layers"] = {{"reachable", layers_.reachable}, {"index", layers_.index},   {"singular", layers_.singular},
                   {"aspects", layers_.aspects},     {"limits", layers_.limits}, {"ghosts", layers_.ghosts}};
  }
  json panels = json::array();
  for (const PanelHeader& h : panel_headers_) {
    panels.push_back({{"tab", h.tab}, {"name", h.name}, {"rect", h.rect}, {"inside", h.inside}});
  }
  j["panels"] = panels;
  json overflow = json::object();
  for (const TabOverflow& o : tab_overflow_) overflow[o.tab] = o.overflow_px;
  j["panel_overflow_px"] = overflow;
  j["panel_tab"] = current_tab_;
  std::vector<double> t = frame_build_times_;
  std::sort(t.begin(), t.end());
  auto pct = [&](double p) { return t.empty() ? 0.0 : 1e3 * t[std::min(t.size() - 1, static_cast<std::size_t>(p * static_cast<double>(t.size())))]; };
  j["frame_build_ms"] = {{"p50", pct(0.5)}, {"p95", pct(0.95)}, {"p99", pct(0.99)}, {"max", pct(1.0)}};
  return j.dump(2);
}

}  // namespace kinhaptics::gui
