// The ImGui panels (paper section 4.1, Fig. 10) around a mechanism's tab: the App's parameter commits and
// `set`, the window and its tabs, study cases, device, evaluation, view and rates (a mechanism's own
// panels are in linkage_panels.cpp). An invalid input shows its message under the widget and changes nothing.
#include <imgui.h>
#include <imgui_internal.h>  // ImGuiWindow: the widgets' extent against the window (layout check)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "app.h"
#include "app_state.h"
#include "kinhaptics/evaluation/report.h"
#include "kinhaptics/scenes/params.h"
#include "kinhaptics/text/number_text.h"
#include "mode_check.h"
#include "panel_items.h"
#include "param_widgets.h"
#include "session_keys.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;

namespace panel_items {

// The item just drawn (a header, a line of text), noted by its name for the status JSON's "panels": its
// rectangle, and whether it lies inside the window and the display.
void NoteItem(PanelUi& ui, const char* name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  const ImVec2 wp = ImGui::GetWindowPos(), ws = ImGui::GetWindowSize();
  const ImVec2 ds = ImGui::GetIO().DisplaySize;
  const bool inside = a.x >= wp.x && a.y >= wp.y && b.x <= wp.x + ws.x && b.y <= wp.y + ws.y && b.x <= ds.x &&
                      b.y <= ds.y && a.x >= 0 && a.y >= 0;
  ui.NoteHeader(name, a.x, a.y, b.x, b.y, inside);
}

bool Header(PanelUi& ui, const char* label, ImGuiTreeNodeFlags flags) {
  if (ui.open_all()) ImGui::SetNextItemOpen(true);
  const bool open = ImGui::CollapsingHeader(label, flags);
  NoteItem(ui, label);
  return open;
}

void NoteLine(PanelUi& ui, const std::string& text) { NoteItem(ui, text.c_str()); }

void ErrorText(const std::string& text) {
  ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 110, 110, 255));
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

}  // namespace panel_items

using panel_items::ErrorText;
using panel_items::Header;
using panel_items::NoteLine;
using panel_items::Rad;
using Side = Session::Side;

std::optional<std::string> App::CommitParams(int m, const engine::SimulationParams& p, const std::string& field) {
  Side& s = session_.side(m);
  if (auto invalid = engine::Validate(p)) {
    s.input_error = scenes::FaultText(*invalid, engine::Kind(p));
    s.input_error_field = field;
    return s.input_error;
  }
  PushUndo(m, false, field);
  s.params = p;
  s.input_error.clear();
  session_.SendParams(m);
  return std::nullopt;
}

const engine::SimulationParams& App::params(int linkage) const { return session_.side(linkage).params; }

void App::ParamWidget(int m, std::string_view key, int index) {
  const scenes::ParamRow* row = scenes::FindParam(key);
  if (row == nullptr) return;  // a key of the table, written in the panels: a programmer's typo
  Side& s = session_.side(m);
  engine::SimulationParams p = s.params;
  const std::string field = ParamField(*row, index);
  if (ParamSlider(*row, p, index)) CommitParams(m, p, field);
  if (!s.input_error.empty() && s.input_error_field == field) ErrorText(s.input_error);
}

std::optional<std::string> App::SetParameter(const std::string& field, const std::string& value, int linkage) {
  const std::optional<SessionKey> key = ParseSessionKey(field);
  if (key == SessionKey::kResults) {
    std::snprintf(results_path_edit_.data(), results_path_edit_.size(), "%s", value.c_str());
    const auto err = SetResultsPath(value);
    if (err) std::snprintf(results_path_edit_.data(), results_path_edit_.size(), "%s", options_.results_path.c_str());
    return err;
  }
  if (key == SessionKey::kStylus) {
    if (value == "reconnect") return ReconnectStylus();
    if (value == "serial" || value == "fivebar") {
      if (!session_.stylus_found()) return field + ": no stylus found";
      MoveStylusTo(mech::Index(*mech::ParseMechanismKind(value)));
      return std::nullopt;
    }
    return field + ": expected serial, fivebar or reconnect, got '" + value + "'";
  }
  if (key == SessionKey::kParticipant) {
    options_.participant = value;
    std::snprintf(participant_edit_.data(), participant_edit_.size(), "%s", value.c_str());
    return std::nullopt;
  }
  // The modes panel's radio buttons by name: what a click on one does (Session::SendMode resolves a working
  // mode's assembly mode, or an assembly mode's working mode, where E is).
  if (key == SessionKey::kPosture || key == SessionKey::kWorkingMode || key == SessionKey::kAssemblyMode) {
    const int m = key == SessionKey::kPosture ? kSerial : kFiveBar;
    engine::Mode mode = session_.side(m).mode;
    const auto sign = [](std::string_view text) {
      const std::optional<int> s = text::ParseWholeNumber(text);
      return s && std::abs(*s) == 1 ? *s : 0;
    };
    if (key == SessionKey::kWorkingMode) {
      const std::vector<std::string_view> s = text::SplitList(value);
      if (s.size() != 2 || sign(s[0]) == 0 || sign(s[1]) == 0) {
        return field + ": expected S1,S2 with signs 1 or -1, got '" + value + "'";
      }
      mode.working = {sign(s[0]), sign(s[1])};
      mode.assembly = 0;
    } else {
      const int a = sign(value);
      if (a == 0) return field + ": expected 1 or -1, got '" + value + "'";
      if (key == SessionKey::kPosture) {
        mode.posture = a;
      } else {
        mode.working = {0, 0};
        mode.assembly = a;
      }
    }
    if (!session_.SendMode(m, mode)) return session_.side(m).mode_refusal;
    return std::nullopt;
  }
  if (key == SessionKey::kSerialCompare || key == SessionKey::kFiveBarCompare) {
    if (value != "on" && value != "off") return field + ": expected on or off, got '" + value + "'";
    session_.SetCompare(key == SessionKey::kSerialCompare ? kSerial : kFiveBar, value == "on");
    return std::nullopt;
  }
  // The names before the parameter table (serial.K, serial.limit1_deg, ...): the error names the key.
  if (auto renamed = scenes::RenamedKeyError(field)) return *renamed;
  const auto ref = scenes::ParseParamKey(field);
  if (!ref) {
    return "unknown parameter '" + field + "' (expected a key of the scene file, e.g. " +
           std::string(scenes::RowOf(mech::ParamId::kLength, 0, engine::MechanismKind::kSerial)->key) + " or " +
           std::string(scenes::KeyOf(mech::ParamId::kCouplerStiffness)) +
           ", or one of the GUI's own: " + SessionKeyList() + ")";
  }
  return SetParamText(*ref->row, ref->index, value, linkage);
}

std::optional<std::string> App::SetParamText(const scenes::ParamRow& row, int index, const std::string& value,
                                             int linkage) {
  // A linkage's own row sets that linkage; a simulation.* row the one named, or both (as a scene does).
  int first = kSerial, last = kFiveBar;
  if (row.scope != scenes::ParamScope::kBoth) {
    first = last = mech::Index(scenes::ScopeKind(row.scope));
    if (linkage >= 0 && linkage != first) {
      return std::string(row.key) + ": a parameter of the " +
             std::string(mech::ShortName(session_.side(first).kind())) + ", not of the " +
             std::string(mech::ShortName(session_.side(linkage).kind()));
    }
  } else if (linkage >= 0) {
    first = last = linkage;
  }
  std::array<engine::SimulationParams, 2> next{session_.side(kSerial).params, session_.side(kFiveBar).params};
  const std::string field = index >= 0 ? ParamField(row, index) : std::string(row.key);
  for (int m = first; m <= last; ++m) {
    if (auto e = scenes::SetFromText(row, index, next[static_cast<std::size_t>(m)], value)) return e;
    if (auto invalid = engine::Validate(next[static_cast<std::size_t>(m)])) {
      session_.side(m).input_error = scenes::FaultText(*invalid, engine::Kind(next[static_cast<std::size_t>(m)]));
      session_.side(m).input_error_field = field;
      return session_.side(m).input_error;
    }
  }
  for (int m = first; m <= last; ++m) CommitParams(m, next[static_cast<std::size_t>(m)], field);
  return std::nullopt;
}

namespace {
// The mechanisms' tabs by their title names (TitleName), then the others.
const std::string kTabNames[kTabCount] = {TitleName(mech::kMechanismKinds[0]), TitleName(mech::kMechanismKinds[1]),
                                          "Device", "Evaluation", "View"};
}  // namespace

void App::NoteHeader(const char* name, double x0, double y0, double x1, double y1, bool inside) {
  const char* tab = kTabNames[current_tab_].c_str();
  for (PanelHeader& h : panel_headers_) {
    if (h.name == name && (h.name == "Study case" || h.tab == tab)) {
      if (!h.inside || inside) h.rect = {x0, y0, x1, y1};
      h.inside = h.inside || inside;
      return;
    }
  }
  panel_headers_.push_back(
      {std::string(std::strcmp(name, "Study case") == 0 ? "" : tab), name, {x0, y0, x1, y1}, inside});
}

// The App as the panels see it.
struct App::PanelHost final : PanelUi {
  PanelHost(App& a, bool all, bool friction) : app(a), all_open(all), friction_open(friction) {}
  App& app;
  bool all_open, friction_open;

  void ParamWidget(int m, std::string_view key, int index) override { app.ParamWidget(m, key, index); }
  void NoteHeader(const char* name, double x0, double y0, double x1, double y1, bool inside) override {
    app.NoteHeader(name, x0, y0, x1, y1, inside);
  }
  bool open_all() const override { return all_open; }
  bool open_friction() const override { return friction_open; }
  void Key(char k) override { app.Key(k); }
  std::optional<std::string> SetResultsPath(const std::string& path) override { return app.SetResultsPath(path); }
};

void App::DrawPanels() {
  const ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(io.DisplaySize.x - static_cast<float>(panel_width_), 0));
  ImGui::SetNextWindowSize(ImVec2(static_cast<float>(panel_width_), io.DisplaySize.y));
  ImGui::Begin("kinhaptics", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  // The tour (`panels tour`): each tab in turn, every header open, scrolled down half a window a frame.
  if (tour_.active) {
    shown_tab_ = tour_.tab;
    open_all_frames_ = std::max(open_all_frames_, 1);
  }
  PanelHost ui(*this, open_all_frames_ > 0, open_friction_frames_ > 0);
  if (open_all_frames_ > 0) --open_all_frames_;
  if (open_friction_frames_ > 0) --open_friction_frames_;
  PanelCases(ui, session_);
  // One tab per mechanism, then the device, the evaluation and the view: every panel a click away, and
  // the window scrolls when the open headers are taller than it.
  if (ImGui::BeginTabBar("tabs", ImGuiTabBarFlags_FittingPolicyResizeDown)) {
    for (int t = 0; t < kTabCount; ++t) {
      const ImGuiTabItemFlags flags = shown_tab_ == t ? ImGuiTabItemFlags_SetSelected : 0;
      if (!ImGui::BeginTabItem(kTabNames[t].c_str(), nullptr, flags)) continue;
      current_tab_ = t;
      if (IsMechanismTab(t)) {
        Side& s = session_.side(t);
        PanelParameters(ui, s);
        PanelKinematics(ui, session_, s);
        PanelDefiners(ui, s);
        PanelFriction(ui, s);
        PanelModes(ui, session_, s);
        PanelBehaviour(ui, s);
        PanelCompare(session_, s);
      } else if (t == kTabDevice) {
        PanelDevice(ui, session_, options_.haply_port);
      } else if (t == kTabEvaluation) {
        EvaluationPanel e{eval_->trials,     eval_->running ? &eval_->current : nullptr,
                          eval_->abandoned,  options_.participant,
                          participant_edit_, results_path_edit_,
                          results_error_};
        PanelEvaluation(ui, session_, e);
      } else {
        PanelView(ui, view_, undo_status_);
        PanelRates(ui, session_, graphics_rate_hz_, frame_build_times_);
      }
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
    // SetSelected shows the tab from the next frame on: keep asking until it is the one drawn.
    if (shown_tab_ == current_tab_) shown_tab_ = -1;
  }
  // How far the widgets reach past the window's visible right edge, for this tab (the layout check).
  {
    const ImGuiWindow* w = ImGui::GetCurrentWindow();
    const double over = std::max(0.0, static_cast<double>(w->DC.CursorMaxPos.x - w->InnerClipRect.Max.x));
    bool found = false;
    for (TabOverflow& o : tab_overflow_) {
      if (o.tab == kTabNames[current_tab_]) {
        o.overflow_px = std::max(o.overflow_px, over);
        found = true;
      }
    }
    if (!found) tab_overflow_.push_back({kTabNames[current_tab_], over, true});
  }
  if (tour_.active && current_tab_ == tour_.tab) {
    const float scroll = ImGui::GetScrollY(), max_scroll = ImGui::GetScrollMaxY();
    ++tour_.step;
    if (tour_.step > 2 && scroll >= max_scroll) {
      tour_.step = 0;
      ImGui::SetScrollY(0);
      if (++tour_.tab >= kTabCount) {
        tour_ = Tour{};
        shown_tab_ = kSerial;
      }
    } else if (tour_.step > 2) {
      ImGui::SetScrollY(std::min(max_scroll, scroll + ImGui::GetWindowHeight() / 2));
    }
  }
  ImGui::End();
}

void PanelCases(PanelUi& ui, Session& session) {
  if (!Header(ui, "Study case", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::TextWrapped("%s",
                     session.scene().title.empty() ? session.scene().path.c_str() : session.scene().title.c_str());
  const std::string preview = session.current_case() >= 0
                                  ? session.scene().cases[static_cast<std::size_t>(session.current_case())].name
                                  : "(none)";
  if (ImGui::BeginCombo("case", preview.c_str())) {
    for (std::size_t i = 0; i < session.scene().cases.size(); ++i) {
      const scenes::StudyCase& c = session.scene().cases[i];
      const std::string label = c.name + "  (" + std::string(mech::ShortName(c.mechanism)) + ")";
      if (ImGui::Selectable(label.c_str(), static_cast<int>(i) == session.current_case()))
        session.SelectCase(static_cast<int>(i));
    }
    ImGui::EndCombo();
  }
  if (session.current_case() >= 0) {
    const scenes::StudyCase& c = session.scene().cases[static_cast<std::size_t>(session.current_case())];
    ImGui::TextWrapped("%s", c.text.c_str());
    ImGui::Text("origin (%.3f, %.3f) m  target (%.3f, %.3f) m", c.p_WOrigin.x(), c.p_WOrigin.y(), c.p_WTarget.x(),
                c.p_WTarget.y());
    if (ImGui::Button("Restart at the origin")) session.SelectCase(session.current_case());
  }
  static char path[256] = "";
  ImGui::SetNextItemWidth(-190);
  ImGui::InputTextWithHint("##scene", "scene file (.toml)", path, sizeof path);
  ImGui::SameLine();
  if (ImGui::Button("Load scene")) session.LoadSceneFile(path);
  ImGui::SameLine();
  if (ImGui::Button("Defaults")) {
    session.scene_error().clear();
    session.ApplyScene(scenes::DefaultScene());
  }
  if (!session.scene_error().empty()) ErrorText(session.scene_error());
}

void PanelDevice(PanelUi& ui, Session& session, const std::string& haply_port) {
  if (!Header(ui, "Device", ImGuiTreeNodeFlags_DefaultOpen)) return;
  // The force device by its own kind: the OpenHaptics stylus or the Haply.
  const std::string dev =
      session.stylus() ? std::string(haptics::ToString(session.stylus()->kind())) : std::string("stylus");
  ImGui::TextWrapped("%s: %s", dev.c_str(), session.stylus_status().c_str());
  ImGui::TextWrapped("Haply ports: %s%s", session.haply_ports().c_str(),
                     haply_port.empty() ? " (kinhaptics gui --haply PORT)" : "");
  if (!session.device_error().empty()) ErrorText(session.device_error());
  if (session.stylus() && (!session.stylus_found() || !session.device_error().empty())) {
    if (ImGui::Button(session.stylus_found() ? "Reconnect stylus" : "Look for the stylus again")) {
      if (auto why = session.ReconnectStylus()) session.stylus_status() = *why;
    }
  }
  if (session.stylus_found()) {
    int side = session.stylus_side();
    ImGui::Text("%s drives:", dev.c_str());
    ImGui::SameLine();
    bool changed = ImGui::RadioButton("serial", &side, kSerial);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("five-bar", &side, kFiveBar);
    if (changed) session.MoveStylusTo(side);
    const Side& s = session.side(session.stylus_side());
    const haptics::WorkspaceMapping map = session.StylusMapping(s);
    const engine::SimulationParams lp = session.LoopParams(s);
    ImGui::Text("1 mm of the %s = %.2f mm of the scene; forces 1:1", dev.c_str(), map.scale);
    ImGui::Text("its forces: %.2f N continuous, %.2f N peak", session.stylus()->info().max_continuous_force,
                session.stylus()->info().max_peak_force);
    if (lp.coupler.stiffness < s.params.coupler.stiffness) {
      ImGui::TextWrapped(
          "coupler K_c %.0f -> %.0f N/m, friction anchor K_f %.0f N/m: felt at %.0f N/m, half the %s%s "
          "%.0f N/m",
          s.params.coupler.stiffness, lp.coupler.stiffness, lp.friction_stiffness,
          std::max(lp.coupler.stiffness, lp.friction_stiffness) * map.scale, dev.c_str(),
          !dev.empty() && dev.back() == 's' ? "'" : "'s",  // the stylus', the haply's
          session.stylus()->info().max_stiffness);
    }
  }
  if (ImGui::Checkbox("friction feedback (stylus, Haply: force; mouse: cursor lag)", &session.force_feedback())) {
    for (auto& sp : session.sides()) sp->loop->Send(haptics::Command::SetForceFeedback(session.force_feedback()));
  }
  for (const auto& sp : session.sides()) {
    const haptics::Snapshot& sn = sp->snap;
    if (sn.device == haptics::DeviceKind::kMouse) {
      // The mouse has no motor: its friction is pseudo-haptic, the cursor's lag (no newtons to show).
      ImGui::TextWrapped("%s: mouse, %s; pseudo-haptic friction: the cursor lags by F(d) / c = %.2f",
                         mech::ShortName(sp->kind()).data(), sn.engaged ? "held" : "free", sn.friction_ratio);
      continue;
    }
    ImGui::Text("%s: %s, %s, %s, |f| %.2f N", mech::ShortName(sp->kind()).data(),
                std::string(haptics::ToString(sn.device)).c_str(), std::string(haptics::ToString(sn.engage)).c_str(),
                sn.engaged ? "held" : "free", sn.f_D_sent.norm());
    if (sn.device_error != haptics::DeviceError::kNone) ErrorText(std::string(haptics::ToString(sn.device_error)));
    if (sn.notice == haptics::Notice::kForcesPaused) {  // the stylus stays; forces resume
      ErrorText(sn.message);
      NoteLine(ui, sn.message);
    }
    if (sn.motors_warm) {
      const char* warm = "  motors warm: at most the continuous force until they have cooled";
      ErrorText(warm);
      NoteLine(ui, warm);
    }
    if (sn.friction_fit.fitted) {
      char line[160];
      std::snprintf(line, sizeof line,
                    "  envelope limit %.2f N; friction c %.2f N (the scene's %.2f N fitted into the envelope)",
                    sn.force_limit, sn.friction_fit.c_rendered, sn.friction_fit.c_scene);
      ImGui::TextWrapped("%s", line);
      std::string noted = std::string(mech::ShortName(sp->kind())) + ":";
      noted += line;
      NoteLine(ui, noted);
    } else {
      ImGui::Text("  envelope limit %.2f N; friction c %.2f N", sn.force_limit, sn.friction_fit.c_rendered);
    }
  }
}

void PanelEvaluation(PanelUi& ui, const Session& session, EvaluationPanel& e) {
  if (!Header(ui, "Evaluation", ImGuiTreeNodeFlags_DefaultOpen)) return;
  if (e.running != nullptr) {
    ImGui::Text("timing: %.2f s, index %.2f..%.2f", e.running->time_s, e.running->index_min, e.running->index_max);
  } else {
    ImGui::TextDisabled("catch the end-effector at the origin (yellow) to start the timer");
  }
  if (!e.abandoned.empty()) ErrorText(e.abandoned);
  // Trials go to the results file under the participant label; a path is checked as soon as it is entered
  // (Enter or leaving the field), and a bad one keeps the last good path with the reason shown.
  ImGui::SetNextItemWidth(-110);
  if (ImGui::InputText("participant", e.participant_edit.data(), e.participant_edit.size())) {
    e.participant = e.participant_edit.data();
  }
  ImGui::SetNextItemWidth(-110);
  ImGui::InputText("results file", e.results_path_edit.data(), e.results_path_edit.size());
  if (ImGui::IsItemDeactivatedAfterEdit()) ui.SetResultsPath(e.results_path_edit.data());
  if (!e.results_error.empty()) ErrorText(e.results_error);
  // Columns sized in proportion to their content, so that the index range fits at 1280 x 720 too.
  if (ImGui::BeginTable("trials", 8,
                        ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg | ImGuiTableFlags_ScrollY |
                            ImGuiTableFlags_ScrollX | ImGuiTableFlags_SizingFixedFit,
                        ImVec2(0, 140))) {
    // The compare ghost's trials (the other behaviour from the same proxy) are marked and tinted, so that
    // they do not read as the student's own.
    ImGui::TableSetupScrollFreeze(1, 1);  // the case stays in view when the table scrolls sideways
    for (const char* h : {"case", "mech.", "behaviour", "device", "friction", "reached", "t [s]", "d min..max"}) {
      ImGui::TableSetupColumn(h);
    }
    ImGui::TableHeadersRow();
    for (const Trial& t : e.trials) {
      ImGui::TableNextRow();
      if (t.ghost) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.45f, 0.90f, 1.0f, 1.0f));
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(t.ghost ? ("ghost: " + t.case_name).c_str() : t.case_name.c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(mech::ShortName(t.mechanism).data());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(t.behaviour == engine::Behaviour::kKinematic ? "kinematic" : "dynamic");
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(t.ghost ? "(none)" : std::string(haptics::ToString(t.device)).c_str());
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(!t.force_feedback ? "off" : t.device == haptics::DeviceKind::kMouse ? "lag" : "force");
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(t.reached ? "yes" : "no");
      ImGui::TableNextColumn();
      ImGui::Text("%.2f", t.time_s);
      ImGui::TableNextColumn();
      ImGui::Text("%.2f..%.2f", t.index_min, t.index_max);
      if (t.ghost) ImGui::PopStyleColor();
    }
    ImGui::EndTable();
  }
  // Mouse against stylus: median time of the reached trials per device, for the current case.
  auto median = [&](haptics::DeviceKind d) {
    std::vector<double> v;
    for (const Trial& t : e.trials) {
      if (t.reached && t.device == d && session.current_case() >= 0 &&
          t.case_name == session.scene().cases[static_cast<std::size_t>(session.current_case())].name &&
          t.mechanism == session.scene().cases[static_cast<std::size_t>(session.current_case())].mechanism) {
        v.push_back(t.time_s);
      }
    }
    return v.empty() ? -1.0 : evaluation::Median(std::move(v));
  };
  // Each force device against the mouse, side by side.
  const double mm = median(haptics::DeviceKind::kMouse);
  bool any = false;
  for (const haptics::DeviceKind d : {haptics::DeviceKind::kStylus, haptics::DeviceKind::kHaply}) {
    const double ms = median(d);
    if (mm > 0 && ms > 0) {
      const std::string name(haptics::ToString(d));
      ImGui::Text("median time: mouse %.2f s, %s %.2f s, ratio %.2f", mm, name.c_str(), ms, mm / ms);
      any = true;
    }
  }
  if (!any) ImGui::TextDisabled("mouse vs stylus/haply: needs reached trials with both");
}

void PanelView(PanelUi& ui, ViewToggles& v, const std::string& undo_status) {
  if (!Header(ui, "View and layers", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::Checkbox("reachable", &v.layers.reachable);
  ImGui::SameLine();
  ImGui::Checkbox("index map", &v.layers.index);
  ImGui::SameLine();
  ImGui::Checkbox("aspects", &v.layers.aspects);
  ImGui::Checkbox("singularities", &v.layers.singular);
  ImGui::SameLine();
  ImGui::Checkbox("joint limits", &v.layers.limits);
  ImGui::SameLine();
  ImGui::Checkbox("ghosts", &v.layers.ghosts);
  // The mode whose map is shown: the serial arm's postures are modes 0, 1 (+1, -1); the five-bar's working
  // modes 0..3 in mechanisms' order.
  const char* modes[] = {"current mode", "(+,+) / posture +1", "(+,-) / posture -1", "(-,+) (five-bar)",
                         "(-,-) (five-bar)"};
  int shown = v.layers.shown_mode + 1;
  if (ImGui::Combo("map of", &shown, modes, 5)) v.layers.shown_mode = shown - 1;
  ImGui::Checkbox("trajectory", &v.trajectory);
  ImGui::SameLine();
  ImGui::Checkbox("legend", &v.legend);
  ImGui::SameLine();
  if (ImGui::Button("clear trajectory")) ui.Key('c');
  if (ImGui::Button("reset view (R)")) ui.Key('r');
  ImGui::SameLine();
  if (ImGui::Button("undo (Ctrl+Z)")) ui.Key('z');
  ImGui::SameLine();
  if (ImGui::Button("help (F1)")) v.help = !v.help;
  ImGui::Checkbox("joint and link names (N)", &v.names);
  ImGui::SameLine();
  ImGui::Checkbox("every case's points", &v.case_points);
  ImGui::Checkbox("links in the definer's colour", &v.link_index_colours);
  ImGui::SameLine();
  ImGui::Checkbox("other posture (serial)", &v.other_posture);
  ImGui::Checkbox("singular curves of every mode (Fig. 7)", &v.layers.all_modes);
  if (!undo_status.empty()) ImGui::TextWrapped("%s", undo_status.c_str());
  ImGui::TextWrapped(
      "left: catch and drag E; right: rotate; middle / wheel: zoom. The legends in the view say "
      "what each colour and line means.");
}

void PanelRates(PanelUi& ui, const Session& session, double graphics_rate_hz,
                const std::vector<double>& frame_build_times) {
  if (!Header(ui, "Rates", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const double last_ms = frame_build_times.empty() ? 0 : 1e3 * frame_build_times.back();
  ImGui::Text("graphics %.1f Hz, frame build %.2f ms", graphics_rate_hz, last_ms);
  for (const auto& sp : session.sides()) {
    const haptics::LoopStats& st = sp->snap.stats;
    ImGui::Text("servo %s: %.1f Hz, overruns %llu, %.2fx real time", mech::ShortName(sp->kind()).data(),
                session.ServoRates()[static_cast<std::size_t>(sp->index)], static_cast<unsigned long long>(st.overruns),
                st.realtime_factor);
  }
}

}  // namespace kinhaptics::gui
