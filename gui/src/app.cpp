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
#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/scenes/runner.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;
using engine::MechanismKind;

namespace {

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

}  // namespace

App::App(const AppOptions& options)
    : options_(options),
      eval_(std::make_unique<Evaluation>()),
      session_({options.scene_path, options.start_servo_threads, options.probe_stylus, options.haply_port}) {
  std::snprintf(results_path_edit_.data(), results_path_edit_.size(), "%s", options_.results_path.c_str());
  std::snprintf(participant_edit_.data(), participant_edit_.size(), "%s", options_.participant.c_str());
  if (auto err = evaluation::CheckResultsFile(options_.results_path)) results_error_ = *err;
  Session::Hooks hooks;
  hooks.end_trial_early = [this](const char* why) { EndTrialEarly(why); };
  hooks.case_selected = [this](int m) { shown_tab_ = m; };  // the panel follows the chosen case
  hooks.device_failed = [this](int m) {
    // A trial the device failed in measures the fault, not the person: dropped, not recorded.
    if (eval_->running && mech::Index(eval_->current.mechanism) == m) {
      eval_->running = false;
      eval_->abandoned = "trial of " + eval_->current.case_name + " abandoned (not recorded): the device failed";
    }
  };
  hooks.mode_sending = [this](int m) { PushUndo(m, true, "mode"); };
  session_.Start(std::move(hooks));
  ResetView();
}

App::~App() = default;  // the session stops the loops before it closes the stylus

Eigen::Vector2d App::ToWorld(int m, const Eigen::Vector2d& p_W) const { return p_W + session_.side(m).offset; }

int App::SideAt(const Eigen::Vector2d& p_world) const {
  // The plane is split at the middle between the two base frames' map boxes.
  return p_world.x() < 0 ? kSerial : kFiveBar;
}

double App::HoverDefiner(int m, const Eigen::Vector2d& p_W) const {
  const Side& s = session_.side(m);
  const auto q = mech::SolveInverse(s.params.linkage, p_W, s.mode);
  if (!q || !mech::WithinLimits(s.params.linkage, *q)) return 0;
  return mech::ComputeDefiners(s.params.linkage, *q).Get(s.params.rendering);
}

void App::ResetView() {
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& sp : session_.sides()) {
    const mech::MapBox b = mech::DefaultBox(sp->params.linkage);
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
  const Side& s = session_.side(m);
  undo_.push_back({m, is_mode, field, s.params, s.mode, last_now_s_});
}

void App::Undo() {
  if (undo_.empty()) {
    undo_status_ = "nothing to undo";
    return;
  }
  const UndoEntry e = undo_.back();
  undo_.pop_back();
  Side& s = session_.side(e.mechanism);
  undoing_ = true;
  const std::string who = s.IsSerial() ? "serial arm" : "five-bar";
  if (e.is_mode) {
    undo_status_ = session_.SendMode(e.mechanism, e.mode) ? "undone: " + who + " back to " + ModeName(s.IsSerial(), e.mode)
                                                 : "undo of the " + who + "'s mode refused: " + s.mode_refusal;
  } else {
    s.params = e.params;
    s.input_error.clear();
    session_.SendParams(e.mechanism);
    undo_status_ = "undone: " + who + " " + e.field;
  }
  undoing_ = false;
}

void App::Key(char k) {
  if (k == 'r') ResetView();
  if (k == 'z') Undo();
  if (k == 'h') view_.help = !view_.help;
  if (k == 'n') view_.names = !view_.names;
  if (k == 'l') view_.legend = !view_.legend;
  if (k == 't') view_.trajectory = !view_.trajectory;
  if (k == 'c') {
    for (auto& s : session_.sides()) s->trajectory.clear();
  }
}

struct App::ScriptHost final : ScriptTarget {
  explicit ScriptHost(App& a) : app(a) {}
  App& app;

  void PointerKnot(const ScriptKnot& k) override { app.SendScriptKnot(k); }
  Eigen::Vector2d EndEffector(int m) const override { return app.session_.side(m).snap.step.p_WE; }
  void Key(char k) override { app.Key(k); }
  void RotateView(double dx_px, double dy_px) override {
    app.frame_.camera.Rotate(dx_px, dy_px);
    app.camera_touched_ = true;
  }
  void ZoomView(double steps) override {
    app.frame_.camera.Zoom(steps);
    app.camera_touched_ = true;
  }
  bool SelectCase(int m, const std::string& name) override {
    const scenes::Scene& scene = app.session_.scene();
    int found = -1;
    for (std::size_t i = 0; i < scene.cases.size() && found < 0; ++i) {
      if (scene.cases[i].name == name && mech::Index(scene.cases[i].mechanism) == m) found = static_cast<int>(i);
    }
    app.session_.SelectCase(found);
    return found >= 0;
  }
  mech::Mode mode(int m) const override { return app.session_.side(m).mode; }
  void SendMode(int m, const mech::Mode& mode) override { app.session_.SendMode(m, mode); }
  bool SetLayer(const std::string& name, bool on) override {
    MapLayerToggles& l = app.view_.layers;
    bool* target = name == "reachable" ? &l.reachable
                   : name == "index"    ? &l.index
                   : name == "singular" ? &l.singular
                   : name == "aspects"  ? &l.aspects
                   : name == "limits"   ? &l.limits
                   : name == "ghosts"   ? &l.ghosts
                   : name == "legend"   ? &app.view_.legend
                   : name == "names"    ? &app.view_.names
                   : name == "cases"    ? &app.view_.case_points
                   : name == "all_modes" ? &l.all_modes
                   : name == "link_colours" ? &app.view_.link_index_colours
                   : name == "posture_ghost" ? &app.view_.other_posture
                                        : nullptr;
    if (target != nullptr) *target = on;
    return target != nullptr;
  }
  void ShowPanels(const std::string& what) override {
    // Order-independent within a frame: `open` lasts long enough for a tab asked for in the same frame.
    if (what == "open") app.open_all_frames_ = 3;
    if (what == "friction") app.open_friction_frames_ = 3;
    if (what == "serial") app.shown_tab_ = kSerial;
    if (what == "fivebar") app.shown_tab_ = kFiveBar;
    if (what == "device") app.shown_tab_ = kTabDevice;
    if (what == "evaluation") app.shown_tab_ = kTabEvaluation;
    if (what == "view") app.shown_tab_ = kTabView;
  }
  void StartTour() override { app.tour_ = Tour{true, 0, 0}; }
  bool TourActive() const override { return app.tour_.active; }
  void LoadScene(const std::string& path) override { app.session_.LoadSceneFile(path); }
  std::optional<std::string> SetParameter(const std::string& key, const std::string& value, int linkage) override {
    return app.SetParameter(key, value, linkage);
  }
};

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
  pointer_.p_W = *hit - session_.side(side).offset;
  if (in_view && io.MouseClicked[0]) {
    // Catch the end-effector under the pointer (within kCatchRadiusPx on the screen).
    const auto e_px = frame_.camera.Project(vp, At(ToWorld(side, session_.side(side).snap.step.p_WE), 0));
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
  if (view_.help && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) view_.help = false;
}

void App::UpdatePointerDevice() {
  // A script gives the devices its path itself (SendScriptKnot); in screenshot mode nothing else moves them.
  if (!ScriptDone() || !options_.use_mouse) return;
  // The pointer drives the mouse device of the mechanism it is over; the other one is released. Each frame's
  // point is a knot a little more than the longest recent frame interval ahead of the device's clock, so that
  // the loop glides between frames instead of jumping at each (mouse_device.h).
  const double interval = *std::max_element(frame_intervals_.begin(), frame_intervals_.end());
  const double delay = std::clamp(1.25 * interval, kLiveDelayMin, kLiveDelayMax);
  for (auto& sp : session_.sides()) {
    Side& s = *sp;
    s.mouse->SetLiveDelay(delay);
    const bool here = pointer_.valid && pointer_.mechanism == s.index;
    const bool held = here && caught_ == s.index && pointer_.pressed;
    if (here) {
      s.mouse->SetCursor(pointer_.p_W, held);
    } else if (s.snap.engaged && s.snap.device == haptics::DeviceKind::kMouse) {
      s.mouse->SetCursor(s.snap.p_WProxy, false);
    }
  }
}

void App::SetScript(std::vector<ScriptStep> steps) {
  script_.Load(std::move(steps));
  script_.SetLookahead(kScriptLookahead);
  script_.SetMargin(kScriptMargin);
  script_used_ = true;
  script_clock_ = 0;
  for (int m = 0; m < 2; ++m) {
    script_mouse_[static_cast<std::size_t>(m)] = session_.side(m).mouse.get();
    script_base_[static_cast<std::size_t>(m)] = session_.side(m).mouse->Now();
  }
}

double App::ScriptClock(double now_s) {
  // A scene load makes new mouse devices (clocks from 0): the script's time goes on from where it was, and
  // the knots still ahead go to the new device.
  for (int m = 0; m < 2; ++m) {
    const auto i = static_cast<std::size_t>(m);
    const haptics::MouseDevice* mouse = session_.side(m).mouse.get();
    if (mouse == script_mouse_[i]) continue;
    script_mouse_[i] = mouse;
    script_base_[i] = mouse->Now() - script_clock_;
    for (const ScriptKnot& k : script_sent_) {
      if (k.t >= script_clock_ && k.pointer.mechanism == m) PushKnot(m, k.t, k.pointer, k.glide);
    }
  }
  // The clock is the device clock of the mechanism the pointer is on (the one a trial is timed on), or of
  // the other while a stylus holds that one; never backwards.
  int ref = script_pointer_mechanism_ >= 0 ? script_pointer_mechanism_ : kSerial;
  if (session_.side(ref).snap.device != haptics::DeviceKind::kMouse) ref = 1 - ref;
  double t = session_.side(ref).mouse->Now() - script_base_[static_cast<std::size_t>(ref)];
  if (session_.side(ref).snap.device != haptics::DeviceKind::kMouse) t = script_clock_ + (now_s - last_now_s_);
  script_clock_ = std::max(script_clock_, t);
  while (!script_sent_.empty() && script_sent_.front().t < script_clock_ - 1.0) script_sent_.pop_front();
  return script_clock_;
}

void App::PushKnot(int m, double t, const ScriptPointer& p, bool glide) {
  haptics::PointerKnot k;
  k.t = script_base_[static_cast<std::size_t>(m)] + t;
  k.p_W = p.p_W;
  k.button = p.valid && p.pressed;
  k.glide = glide;
  session_.side(m).mouse->PushKnot(k);
}

void App::SendScriptKnot(const ScriptKnot& k) {
  const int m = k.pointer.mechanism;
  if (m < 0 || m > 1) return;
  // Onto the other mechanism: the one it leaves is let go where it was.
  if (script_pointer_mechanism_ >= 0 && script_pointer_mechanism_ != m) {
    ScriptPointer left = script_last_;
    left.pressed = false;
    PushKnot(script_pointer_mechanism_, k.t, left, false);
    // The two loops' clocks drift apart (each skips the deadlines it misses): the script's time is m's
    // device clock from now on, as it was the other's until now.
    script_base_[static_cast<std::size_t>(m)] = session_.side(m).mouse->Now() - script_clock_;
  }
  PushKnot(m, k.t, k.pointer, k.glide);
  script_sent_.push_back(k);
  script_pointer_mechanism_ = m;
  script_last_ = k.pointer;
}

void App::UpdateTrajectories() {
  // From every tick since the last frame (the trajectory, like the trial, does not depend on the frame
  // rate), a point every kTrajectoryStep; without a trace, the frame's snapshot.
  for (auto& sp : session_.sides()) {
    Side& s = *sp;
    auto add = [&](bool engaged, const Eigen::Vector2d& p, double definer) {
      if (!engaged) return;
      if (!s.trajectory.empty() && (s.trajectory.back().p_W - p).norm() < kTrajectoryStep) return;
      if (s.trajectory.size() >= kTrajectoryMax) s.trajectory.erase(s.trajectory.begin());
      s.trajectory.push_back({p, definer});
    };
    if (s.ticks.empty()) {
      add(s.snap.engaged, s.snap.step.p_WE, s.snap.step.definer);
    } else {
      for (const haptics::TickSample& t : s.ticks) add(t.engaged, t.p_WE, t.definer);
    }
  }
}

void App::UpdateEvaluation() {
  if (session_.current_case() < 0) return;
  const scenes::StudyCase& c = session_.scene().cases[static_cast<std::size_t>(session_.current_case())];
  const Side& s = session_.side(mech::Index(c.mechanism));
  // Every tick of the loop since the last frame, so that a trial's start, end and time are the ticks' (to the
  // servo period), whatever the frame rate. Without a trace (a loop nobody ticks) the frame's snapshot.
  tick_snap_ = s.snap;
  if (s.ticks.empty()) {
    haptics::TickSample t;
    t.tick = s.snap.tick;
    t.time = s.snap.step.time;
    t.p_WE = s.snap.step.p_WE;
    t.definer = s.snap.step.definer;
    t.engaged = s.snap.engaged;
    t.f_D_command = s.snap.f_D_command;
    t.f_D_sent = s.snap.f_D_sent;
    t.c_rendered = s.snap.friction_fit.c_rendered;
    t.obstacle_contact = s.snap.step.obstacle_contact;
    t.obstacle_penetration = s.snap.step.obstacle_penetration;
    t.device = s.snap.device;
    t.force_feedback = s.snap.force_feedback;
    t.compare = s.snap.compare;
    t.ghost_p_WE = s.snap.ghost.p_WE;
    t.ghost_definer = s.snap.ghost.definer;
    t.ghost_force = s.snap.ghost.ForceOnProxy().norm();
    if (t.tick != last_evaluated_tick_) EvaluateTick(c, s, t);
    return;
  }
  for (const haptics::TickSample& t : s.ticks) EvaluateTick(c, s, t);
}

void App::EvaluateTick(const scenes::StudyCase& c, const Side& s, const haptics::TickSample& t) {
  Evaluation& ev = *eval_;
  last_evaluated_tick_ = t.tick;
  // The recorder reads a snapshot: this tick's figures in the frame's copy.
  haptics::Snapshot& snap = tick_snap_;
  snap.step.time = t.time;
  snap.step.p_WE = t.p_WE;
  snap.step.definer = t.definer;
  snap.engaged = t.engaged;
  snap.f_D_command = t.f_D_command;
  snap.f_D_sent = t.f_D_sent;
  snap.friction_fit.c_rendered = t.c_rendered;
  snap.step.obstacle_contact = t.obstacle_contact;
  snap.step.obstacle_penetration = t.obstacle_penetration;
  const Eigen::Vector2d p = t.p_WE;
  if (!ev.running) {
    if (t.engaged && (p - c.p_WOrigin).norm() <= c.catch_radius) {
      ev.running = true;
      ev.abandoned.clear();
      ev.recorder.Start(t.time, p);
      ev.current = Trial{};
      static_cast<evaluation::TrialMetrics&>(ev.current) = ev.recorder.metrics();
      ev.current.case_name = c.name;
      ev.current.mechanism = c.mechanism;
      ev.current.device = t.device;
      ev.current.force_feedback = t.force_feedback;
      ev.current.behaviour = s.params.behaviour;
      UpdateCompareTrial(t, CompareTrialStep::kStart);
    }
    return;
  }
  Trial& tr = ev.current;
  ev.recorder.Add(snap, ev.recorder.SinceLast(t.time), t.obstacle_penetration);
  static_cast<evaluation::TrialMetrics&>(tr) = ev.recorder.metrics();
  if (tr.obstacle_penetration_max_m > evaluation::kObstacleTolerance) {
    RecordTrial(tr);  // E went into an obstacle: recorded as not reached
    ev.running = false;
  } else if ((p - c.p_WTarget).norm() <= c.catch_radius) {
    tr.reached = true;
    RecordTrial(tr);
    UpdateCompareTrial(t, CompareTrialStep::kEnd);
    ev.running = false;
  } else if (!t.engaged) {
    RecordTrial(tr);  // let go before the target: recorded as not reached
    UpdateCompareTrial(t, CompareTrialStep::kEnd);
    ev.running = false;
  } else {
    UpdateCompareTrial(t, CompareTrialStep::kUpdate);
  }
}

std::optional<std::string> App::SetResultsPath(const std::string& path) {
  if (auto err = evaluation::CheckResultsFile(path)) {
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
  end_note_tab_ = true;  // the Evaluation tab, where this is said, once the case or scene change has shown its own
}

void App::RecordTrial(const Trial& t) {
  eval_->trials.push_back(t);
  evaluation::TrialResult r;
  r.timestamp = evaluation::UtcTimestamp();
  r.participant = options_.participant;
  r.scene = session_.scene().path;
  r.case_name = t.case_name;
  r.mechanism = std::string(mech::ToString(t.mechanism));
  r.device = std::string(haptics::ToString(t.device));
  r.force_feedback = t.force_feedback;
  r.behaviour = std::string(engine::ToString(t.behaviour));
  r.reached = t.reached;
  static_cast<evaluation::TrialMetrics&>(r) = t;
  if (auto err = evaluation::AppendResult(options_.results_path, r)) {
    results_error_ = *err;
  } else {
    results_error_.clear();  // written: an older complaint (a refused path) is stale now
  }
}

void App::UpdateMaps(double now_s) {
  for (auto& sp : session_.sides()) {
    Side& s = *sp;
    const int mode = view_.layers.shown_mode >= 0 ? std::min(view_.layers.shown_mode, s.IsSerial() ? 1 : 3) : s.ModeIndex();
    const bool dragging = now_s - s.params_changed_s < kSliderRestSeconds;
    s.maps.Update(s.params, dragging ? kMapCellsDragging : kMapCells, mode, s.params.rendering, view_.layers, s.offset,
                  &frame_.maps[static_cast<std::size_t>(s.index)]);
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
  for (const auto& sp : session_.sides()) {
    lo = lo.cwiseMin(frame_.maps[static_cast<std::size_t>(sp->index)].lo);
    hi = hi.cwiseMax(frame_.maps[static_cast<std::size_t>(sp->index)].hi);
  }
  lo -= Eigen::Vector2d(0.1, 0.1);
  hi += Eigen::Vector2d(0.1, 0.1);
  DrawGrid(frame_.opaque, lo, hi, 0.05, std::max(0.0008, 1.0 * mpp), kGridZ, {0.26f, 0.27f, 0.30f, 1.f});
  grid_lo_ = lo;

  for (const auto& sp : session_.sides()) {
    const Side& s = *sp;
    const int mode = view_.layers.shown_mode >= 0 ? std::min(view_.layers.shown_mode, s.IsSerial() ? 1 : 3) : s.ModeIndex();
    s.maps.AddCurves(frame_.overlay, view_.layers, mode, s.offset, std::max(0.0012, 2.0 * mpp), kCurveZ);
    const engine::StepOutput& st = s.snap.step;
    // The links in their mechanism's colour, or (the paper's manipulator colour changing) in the definer's.
    const Rgba link = view_.link_index_colours ? DefinerColour(st.definer) : s.IsSerial() ? kSerialLinkColour : kFiveBarLinkColour;
    link_colour_[static_cast<std::size_t>(s.index)] = link;
    if (s.IsSerial()) {
      const mech::SerialArm& arm = *mech::AsSerial(s.snap.params.linkage);
      DrawSerialArm(frame_.opaque, arm, st.q, s.offset, link);
      if (view_.other_posture) {
        // The other posture at the same E (the inverse kinematics' second solution), as an outline.
        if (const auto q = mech::SolveInverse(arm, st.p_WE, -st.mode.posture)) {
          constexpr Rgba kPostureGhost{1.0f, 0.75f, 0.35f, 0.75f};
          const double gz = kLinkZ + 2 * kLinkHeight + 0.004;
          const Eigen::Vector2d elbow = s.offset + mech::ElbowPosition(arm, *q);
          frame_.transparent.AddSegment(s.offset, elbow, 0.008, gz, kPostureGhost);
          frame_.transparent.AddSegment(elbow, s.offset + st.p_WE, 0.008, gz, kPostureGhost);
          frame_.transparent.AddDisc(elbow, 0.01, gz, kPostureGhost);
        }
      }
    } else {
      mech::FiveBarConfig c{st.q.x(), st.q.y(), st.theta3, st.theta4};
      const mech::FiveBar& fb = *mech::AsFiveBar(s.snap.params.linkage);  // the geometry in force in the loop (q belongs to it)
      DrawFiveBar(frame_.opaque, fb, c, s.offset, link);
      if (view_.layers.ghosts) {
        // The other assembly mode at the same actuated angles, and the other working modes at the same E.
        const auto direct = mech::SolveDirectBoth(fb, st.q);
        for (const auto& d : direct) {
          if (d && mech::AssemblyMode(*d) != mech::AssemblyMode(c)) {
            DrawFiveBarGhost(frame_.transparent, fb, *d, s.offset, 0.003, kLinkZ,
                             FromLegend(figures::FindLegendEntry("assembly_ghost")->colour, 0.55f));
          }
        }
        const auto inverse = mech::SolveInverseAll(fb, st.p_WE);
        for (std::size_t i = 0; i < inverse.size(); ++i) {
          if (inverse[i] && static_cast<int>(i) != mech::WorkingModeIndex(mech::GetWorkingMode(c))) {
            DrawFiveBarGhost(frame_.transparent, fb, *inverse[i], s.offset, 0.0025, kLinkZ,
                             FromLegend(figures::FindLegendEntry("working_ghost")->colour, 0.35f));
          }
        }
      }
    }
    DrawCompareGhost(s);
    // Trajectory in the cue colours.
    if (view_.trajectory && s.trajectory.size() >= 2) {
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
  if (view_.case_points) {
    for (std::size_t i = 0; i < session_.scene().cases.size(); ++i) {
      if (static_cast<int>(i) == session_.current_case()) continue;
      const scenes::StudyCase& c = session_.scene().cases[i];
      const int m = mech::Index(c.mechanism);
      const double r = std::max(0.6 * c.catch_radius, 4 * mpp);
      Rgba o = kOriginLabelColour, t = kTargetLabelColour;
      o.r *= 0.7f, o.g *= 0.7f, o.b *= 0.7f, t.r *= 0.7f, t.g *= 0.7f, t.b *= 0.7f;
      frame_.overlay.AddDisc(ToWorld(m, c.p_WOrigin), r, kMarkerZ, o, 0.5 * r);
      frame_.overlay.AddDisc(ToWorld(m, c.p_WTarget), r, kMarkerZ, t, 0.5 * r);
    }
  }
  // Origin (yellow) and target (pink) of the current study case.
  if (session_.current_case() >= 0) {
    const scenes::StudyCase& c = session_.scene().cases[static_cast<std::size_t>(session_.current_case())];
    const int m = mech::Index(c.mechanism);
    const double r = std::max(c.catch_radius, 5 * mpp);
    frame_.overlay.AddDisc(ToWorld(m, c.p_WOrigin), r, kMarkerZ, kOriginLabelColour, 0.6 * r);
    frame_.overlay.AddDisc(ToWorld(m, c.p_WTarget), r, kMarkerZ, kTargetLabelColour, 0.6 * r);
    const int contact = session_.side(static_cast<std::size_t>(m)).snap.step.obstacle_contact;
    for (std::size_t i = 0; i < c.obstacles.size(); ++i) {
      const scenes::Obstacle& o = c.obstacles[i];
      // Brown, not the grey of "reachable in another mode only" (legend_overlay.cpp's kViewEntries).
      frame_.transparent.AddCylinder(ToWorld(m, o.p_WC), o.radius, 0, 0.006, {0.55f, 0.40f, 0.27f, 0.60f}, 48);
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
  for (const auto& sp : session_.sides()) {
    // A stylus drives its mechanism's cursor (its button catches, in the servo loop).
    if (caught_ < 0 && haptics::IsForceDevice(sp->snap.device)) {
      m = sp->index;
      stylus = true;
    }
  }
  if (m < 0 || (!pointer_.valid && caught_ < 0 && !stylus)) return;
  const Side& s = session_.side(m);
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

// What runs on a mechanism, said under it: the behaviour, and the device with how it renders the friction
// (the mouse has no motor: the cursor's lag is its friction, pseudo-haptics; a stylus or Haply: a force).
std::string App::RunningText(const Side& s) const {
  std::string t = s.params.behaviour == engine::Behaviour::kKinematic ? "kinematic" : "dynamic";
  const haptics::DeviceKind d = s.snap.device;
  if (d == haptics::DeviceKind::kMouse) {
    t += s.snap.force_feedback ? ", mouse: friction as cursor lag" : ", mouse: no friction cue";
  } else {
    t += ", " + std::string(haptics::ToString(d)) + (s.snap.force_feedback ? ": friction as force" : ": no force");
  }
  return t;
}

void App::DrawBanners() {
  // Errors on screen, in banners at the top of the view, over everything (the panels, the help, the
  // legends): the scene loader's line, a device that failed, forces paused. Wrapped to the view's width.
  banners_.clear();
  ImDrawList* fg = ImGui::GetForegroundDrawList();
  const Viewport& vp = frame_.view;
  float y = static_cast<float>(vp.y) + 10;
  auto banner = [&](const std::string& text) {
    const float wrap = std::max(100.f, static_cast<float>(vp.width) - 20 - 16);
    const ImVec2 size = ImGui::CalcTextSize(text.c_str(), nullptr, false, wrap);
    const ImVec2 a(static_cast<float>(vp.x) + 10, y);
    const ImVec2 b(a.x + size.x + 16, a.y + size.y + 12);
    fg->AddRectFilled(a, b, IM_COL32(150, 20, 25, 245), 4.f);
    fg->AddText(nullptr, 0.f, ImVec2(a.x + 8, a.y + 6), IM_COL32(255, 255, 255, 255), text.c_str(), nullptr, wrap);
    const PxRect r{a.x, a.y, b.x, b.y};
    banners_.push_back({text, r});
    layout_.Block("banner", text, r);
    y = b.y + 6;
  };
  if (!session_.scene_error().empty()) {
    banner("Scene not loaded: " + session_.scene_error() + "  (still showing " +
           (session_.scene().path == "<default>" ? std::string("the default scene") : session_.scene().path) + ")");
  }
  if (!session_.device_error().empty()) banner("Device: " + session_.device_error());
  // A dt too small for this machine: the servo loop cuts its wakes' ticks and runs slower than real time.
  for (const auto& sp : session_.sides()) {
    if (!sp->snap.stats.behind) continue;
    char text[200];
    std::snprintf(text, sizeof(text), "%s: simulation running at %.2fx real time: dt = %g s too small for this machine",
                  sp->IsSerial() ? "serial arm" : "five-bar", sp->snap.stats.realtime_factor, sp->snap.params.dt);
    banner(text);
  }
  // A force error pauses the forces (the stylus stays): said while it lasts, gone when they resume.
  for (const auto& sp : session_.sides()) {
    if (sp->snap.notice != haptics::Notice::kForcesPaused) continue;
    std::string text = sp->IsSerial() ? "serial arm: " : "five-bar: ";
    text += sp->snap.message;
    banner(text);
  }
}

void App::DrawOverlays() {
  ImDrawList* dl = ImGui::GetBackgroundDrawList();
  const Viewport& vp = frame_.view;
  dl->PushClipRect(ImVec2(static_cast<float>(vp.x), static_cast<float>(vp.y)),
                   ImVec2(static_cast<float>(vp.x + vp.width), static_cast<float>(vp.y + vp.height)));
  // The cursor: a disc in the cue colour, 1x to 2x, with a dark rim and a white ring outside it, so that it
  // reads over every colour of the maps (the green cursor on the green map, the red on the red).
  if (cursor_.visible) {
    const ImVec2 c(static_cast<float>(cursor_.px.x()), static_cast<float>(cursor_.px.y()));
    const float r = static_cast<float>(cursor_.radius_px);
    dl->AddCircleFilled(c, r + 4.0f, IM_COL32(245, 245, 250, 255), 40);
    dl->AddCircleFilled(c, r + 2.5f, IM_COL32(10, 10, 12, 255), 40);
    dl->AddCircleFilled(c, r, ToImColour(cursor_.colour), 40);
  }
  // Origin and target labels, over everything in the view (obstacles, links, the cursor): outlined text on
  // the far side of each point from the other one if that spot is free, with a leader line back to the point.
  case_labels_.clear();
  if (session_.current_case() >= 0) {
    const scenes::StudyCase& c = session_.scene().cases[static_cast<std::size_t>(session_.current_case())];
    const int m = mech::Index(c.mechanism);
    const auto po = frame_.camera.Project(vp, At(ToWorld(m, c.p_WOrigin), kMarkerZ));
    const auto pt = frame_.camera.Project(vp, At(ToWorld(m, c.p_WTarget), kMarkerZ));
    if (po && pt) {
      const Eigen::Vector2d d = (*pt - *po).norm() > 1 ? Eigen::Vector2d((*pt - *po).normalized()) : Eigen::Vector2d(1, 0);
      auto label = [&](const Eigen::Vector2d& at, const Eigen::Vector2d& dir, const Rgba& col, const char* text) {
        const ImVec2 size = ImGui::CalcTextSize(text);
        std::vector<Eigen::Vector2d> offsets;
        for (double k : {1.0, 1.8, 2.6}) {
          const Eigen::Vector2d centre = dir * (24 * k + size.x / 2);
          offsets.push_back(centre - Eigen::Vector2d(size.x / 2, size.y / 2));
        }
        for (const Eigen::Vector2d& o : LabelLayout::Around(size.x, size.y, 16)) offsets.push_back(o);
        const Eigen::Vector2d a = layout_.Place("case", text, at, size.x, size.y, offsets, 2.0);
        const Eigen::Vector2d centre = a + Eigen::Vector2d(size.x / 2, size.y / 2);
        const Eigen::Vector2d u = (centre - at).norm() > 1 ? Eigen::Vector2d((centre - at).normalized()) : dir;
        const ImVec2 from(static_cast<float>(at.x() + u.x() * 8), static_cast<float>(at.y() + u.y() * 8));
        // The leader ends at the label's box.
        const double tx = std::abs(u.x()) > 1e-9 ? (size.x / 2 + 2) / std::abs(u.x()) : 1e9;
        const double ty = std::abs(u.y()) > 1e-9 ? (size.y / 2 + 2) / std::abs(u.y()) : 1e9;
        const Eigen::Vector2d end = centre - u * std::min(tx, ty);
        const ImVec2 to(static_cast<float>(end.x()), static_cast<float>(end.y()));
        dl->AddLine(from, to, IM_COL32(10, 10, 12, 255), 4.f);
        dl->AddLine(from, to, ToImColour(col), 1.5f);
        OutlinedText(dl, ImVec2(static_cast<float>(a.x()), static_cast<float>(a.y())), ToImColour(col), text);
        case_labels_.push_back({text, {a.x() - 2.0, a.y() - 2.0, a.x() + size.x + 2.0, a.y() + size.y + 2.0}, col});
      };
      label(*po, -d, kOriginLabelColour, "origin");
      label(*pt, d, kTargetLabelColour, "target");
    }
  }
  // Labels under each mechanism's map: the live mode (the panel shows the same one), what runs there, and
  // under them why a mode change was refused.
  const char* names[2] = {"Serial RR arm", "Five-bar"};
  for (const auto& sp : session_.sides()) {
    const PlaneImage& img = frame_.maps[static_cast<std::size_t>(sp->index)];
    const auto px = frame_.camera.Project(vp, At({(img.lo.x() + img.hi.x()) / 2, img.lo.y()}, 0));
    if (!px) continue;
    const std::string label = std::string(names[sp->index]) + "  -  " + ModeName(sp->IsSerial(), sp->snap.step.mode);
    const std::string running = RunningText(*sp);
    const ImVec2 ls = ImGui::CalcTextSize(label.c_str());
    const ImVec2 rs = ImGui::CalcTextSize(running.c_str());
    const double w = std::max(ls.x, rs.x), h = ls.y + rs.y + 2;
    std::vector<Eigen::Vector2d> offsets;
    for (double dy : {6.0, 6.0 + h, -6.0 - h, 6.0 + 2 * h, -6.0 - 2 * h}) {
      for (double dx : {0.0, -0.25, 0.25, -0.5, 0.5, -0.75, 0.75, 1.0, -1.0}) offsets.push_back({-w / 2 + dx * w, dy});
    }
    const Eigen::Vector2d at = layout_.Place("mode", label + " / " + running, *px, w, h, offsets, 1.0);
    OutlinedText(dl, ImVec2(static_cast<float>(at.x() + (w - ls.x) / 2), static_cast<float>(at.y())),
                 IM_COL32(225, 225, 230, 255), label.c_str());
    OutlinedText(dl, ImVec2(static_cast<float>(at.x() + (w - rs.x) / 2), static_cast<float>(at.y()) + ls.y + 2),
                 IM_COL32(170, 205, 235, 255), running.c_str());
    if (!sp->mode_refusal.empty()) {
      const float wrap = static_cast<float>(vp.width) / 2 - 20;
      const ImVec2 fs = ImGui::CalcTextSize(sp->mode_refusal.c_str(), nullptr, false, wrap);
      std::vector<Eigen::Vector2d> below;
      const Eigen::Vector2d centre(at.x() + w / 2, at.y() + h + 6);
      for (double dy : {0.0, 20.0, 40.0, -2 * h - fs.y - 18}) {
        for (double dx : {0.0, -0.3, 0.3}) below.push_back({-fs.x / 2 - 6 + dx * fs.x, dy});
      }
      const Eigen::Vector2d ra = layout_.Place("refusal", sp->mode_refusal, centre, fs.x + 12, fs.y + 6, below, 0.0);
      dl->AddRectFilled(ImVec2(static_cast<float>(ra.x()), static_cast<float>(ra.y())),
                        ImVec2(static_cast<float>(ra.x() + fs.x + 12), static_cast<float>(ra.y() + fs.y + 6)),
                        ToImColour(kRefusalBackground), 4.f);
      dl->AddText(nullptr, 0.f, ImVec2(static_cast<float>(ra.x()) + 6, static_cast<float>(ra.y()) + 3),
                  IM_COL32(255, 255, 255, 255), sp->mode_refusal.c_str(), nullptr, wrap);
    }
  }
  for (const auto& sp : session_.sides()) DrawCompareLabel(*sp, dl);
  if (view_.case_points) {
    for (std::size_t i = 0; i < session_.scene().cases.size(); ++i) {
      if (static_cast<int>(i) == session_.current_case()) continue;
      const scenes::StudyCase& c = session_.scene().cases[i];
      const int m = mech::Index(c.mechanism);
      for (int end = 0; end < 2; ++end) {
        const auto p = frame_.camera.Project(vp, At(ToWorld(m, end == 0 ? c.p_WOrigin : c.p_WTarget), kMarkerZ));
        if (!p) continue;
        const std::string text = c.name + (end == 0 ? " o" : " t");
        const ImVec2 size = ImGui::CalcTextSize(text.c_str());
        const Eigen::Vector2d a = layout_.Place("case_point", text, *p, size.x, size.y, LabelLayout::Around(size.x, size.y, 8), 1.0);
        OutlinedText(dl, ImVec2(static_cast<float>(a.x()), static_cast<float>(a.y())),
                     ToImColour(end == 0 ? kOriginLabelColour : kTargetLabelColour), text.c_str());
      }
    }
  }
  dl->PopClipRect();
}

// Dear ImGui's example loop, inside one frame: new frame, input, the state it moves, the view, the panels,
// then what goes out (the renderer draws frame() and ImGui's draw data afterwards).
void App::BuildFrame(double now_s) {
  const auto build_start = std::chrono::steady_clock::now();
  NewFrame(now_s);
  Input(now_s);
  Update(now_s);
  BuildView();
  if (show_panels_) DrawPanels();
  DrawHelp();
  EndFrame(now_s, build_start);
}

void App::NewFrame(double now_s) {
  const ImGuiIO& io = ImGui::GetIO();
  const double dt = now_s - last_now_s_;
  if (frame_index_ > 0 && dt > 0) {
    graphics_rate_hz_ = graphics_rate_hz_ > 0 ? 0.9 * graphics_rate_hz_ + 0.1 / dt : 1.0 / dt;
    frame_intervals_[static_cast<std::size_t>(frame_index_) % frame_intervals_.size()] = dt;
  }
  if (frame_index_ == 0) first_now_s_ = now_s;
  last_now_s_ = now_s;
  session_.SetNow(now_s);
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
}

void App::Input(double now_s) {
  // The script's clock first, then the ticks: every tick up to the clock is evaluated before a step due at
  // it runs (a case change ends the trial it interrupts after its last tick, not after the last frame's).
  const double script_t = script_used_ ? ScriptClock(now_s) : 0;
  session_.ReadSnapshots();
  UpdateEvaluation();
  ScriptHost host(*this);
  if (script_used_) {
    const bool was_running = !script_.Done();
    script_.Step(script_t, frame_index_, host);
    // The pointer as the devices have it now (the knots ahead are not shown before their time), while the
    // script owns it: until its end, or for good in screenshot mode (then the mouse takes over).
    if (was_running || !options_.use_mouse) {
      pointer_ = script_.PointerAt(script_t);
      caught_ = pointer_.valid && pointer_.pressed ? pointer_.mechanism : -1;
    }
  }
  HandleMouse();
  HandleKeys();
  UpdatePointerDevice();
  // The panel follows the hand: catching a mechanism shows its tab (when a mechanism's tab is shown); a trial
  // ended early shows the Evaluation tab, where the note says why.
  if (caught_ >= 0 && caught_ != last_caught_tab_ && (current_tab_ == kSerial || current_tab_ == kFiveBar)) {
    shown_tab_ = caught_;
  }
  last_caught_tab_ = caught_;
  if (end_note_tab_) {
    shown_tab_ = kTabEvaluation;
    end_note_tab_ = false;
  }
}

void App::Update(double now_s) {
  UpdateTrajectories();
  UpdateMaps(now_s);
}

void App::BuildView() {
  BuildGeometry();
  BuildCursor();
  // The view's text, placed through one layout (label_layout.h): the banners first (they go over
  // everything), then the legends, then the labels, each clear of what is already there.
  const Viewport& vp = frame_.view;
  layout_.Reset({vp.x, vp.y, vp.x + vp.width, vp.y + vp.height});
  DrawBanners();
  DrawLegends();
  DrawOverlays();
  DrawNames();
}

void App::EndFrame(double now_s, std::chrono::steady_clock::time_point build_start) {
  session_.FlushCommands(now_s);
  ++frame_index_;
  const double build = std::chrono::duration<double>(std::chrono::steady_clock::now() - build_start).count();
  if (frame_build_times_.size() < kFrameTimesMax) frame_build_times_.push_back(build);
}

}  // namespace kinhaptics::gui
