// The frame's input: undo, the keys and the mouse, the pointer device, and the script that plays them (its
// steps through ScriptHost, its pointer as knots for the loops), read each frame by App::Input.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app.h"
#include "app_state.h"
#include "mode_check.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;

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
  const std::string who(mech::ShortName(s.kind()));
  if (e.is_mode) {
    undo_status_ = session_.SendMode(e.mechanism, e.mode)
                       ? "undone: " + who + " back to " + mech::ModeText(s.kind(), e.mode)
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
    bool* target = name == "reachable"       ? &l.reachable
                   : name == "index"         ? &l.index
                   : name == "singular"      ? &l.singular
                   : name == "aspects"       ? &l.aspects
                   : name == "limits"        ? &l.limits
                   : name == "ghosts"        ? &l.ghosts
                   : name == "legend"        ? &app.view_.legend
                   : name == "names"         ? &app.view_.names
                   : name == "cases"         ? &app.view_.case_points
                   : name == "all_modes"     ? &l.all_modes
                   : name == "link_colours"  ? &app.view_.link_index_colours
                   : name == "posture_ghost" ? &app.view_.other_posture
                                             : nullptr;
    if (target != nullptr) *target = on;
    return target != nullptr;
  }
  void ShowPanels(const std::string& what) override {
    // Order-independent within a frame: `open` lasts long enough for a tab asked for in the same frame.
    if (what == "open") app.open_all_frames_ = 3;
    if (what == "friction") app.open_friction_frames_ = 3;
    if (const auto kind = mech::ParseMechanismKind(what)) app.shown_tab_ = mech::Index(*kind);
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
  if (caught_ >= 0 && caught_ != last_caught_tab_ && IsMechanismTab(current_tab_)) {
    shown_tab_ = caught_;
  }
  last_caught_tab_ = caught_;
  if (end_note_tab_) {
    shown_tab_ = kTabEvaluation;
    end_note_tab_ = false;
  }
}

}  // namespace kinhaptics::gui
