// The ImGui panels (paper section 4.1, Fig. 10): parameters, kinematics, definers and plots, friction,
// modes, behaviour, device, study cases, evaluation, view and rates. Angles are shown in degrees (the _deg
// variables) and stored in radians; an invalid input shows its message under the widget and changes nothing.
#include <imgui.h>
#include <imgui_internal.h>  // ImGuiWindow: the widgets' extent against the window (layout check)

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <span>

#include "app.h"
#include "app_state.h"
#include "mode_check.h"
#include "param_widgets.h"
#include "plot.h"
#include "kinhaptics/mechanisms/fast_kinematics.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/text/number_text.h"
#include "kinhaptics/scenes/params.h"
#include "kinhaptics/evaluation/report.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;

namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;
float Deg(double rad) { return static_cast<float>(rad * kDegPerRad); }
double Rad(double deg) { return deg / kDegPerRad; }

const char* kRenderingNames[] = {"inside", "outside", "composed"};

using Side = Session::Side;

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

// A collapsing header; all of them open while the script's `panels open` lasts. Each one drawn is noted.
bool Header(PanelUi& ui, const char* label, ImGuiTreeNodeFlags flags = 0) {
  if (ui.open_all()) ImGui::SetNextItemOpen(true);
  const bool open = ImGui::CollapsingHeader(label, flags);
  NoteItem(ui, label);
  return open;
}

// The line of text just drawn, noted like a header (by its text), so that a script can tell it was on screen.
void NoteLine(PanelUi& ui, const std::string& text) { NoteItem(ui, text.c_str()); }

void ErrorText(const std::string& text) {
  ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 110, 110, 255));
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

}  // namespace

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
  if (field == "evaluation.results") {
    std::snprintf(results_path_edit_.data(), results_path_edit_.size(), "%s", value.c_str());
    const auto err = SetResultsPath(value);
    if (err) std::snprintf(results_path_edit_.data(), results_path_edit_.size(), "%s", options_.results_path.c_str());
    return err;
  }
  if (field == "device.stylus") {
    if (value == "reconnect") return ReconnectStylus();
    if (value == "serial" || value == "fivebar") {
      if (!session_.stylus_found()) return std::string("device.stylus: no stylus found");
      MoveStylusTo(value == "serial" ? kSerial : kFiveBar);
      return std::nullopt;
    }
    return "device.stylus: expected serial, fivebar or reconnect, got '" + value + "'";
  }
  if (field == "evaluation.participant") {
    options_.participant = value;
    std::snprintf(participant_edit_.data(), participant_edit_.size(), "%s", value.c_str());
    return std::nullopt;
  }
  // The modes panel's radio buttons by name: what a click on one does (Session::SendMode resolves a working
  // mode's assembly mode, or an assembly mode's working mode, where E is).
  if (field == "serial.posture" || field == "fivebar.working_mode" || field == "fivebar.assembly_mode") {
    const int m = field == "serial.posture" ? kSerial : kFiveBar;
    engine::Mode mode = session_.side(m).mode;
    const auto sign = [](std::string_view text) {
      const std::optional<int> s = text::ParseWholeNumber(text);
      return s && std::abs(*s) == 1 ? *s : 0;
    };
    if (field == "fivebar.working_mode") {
      const std::vector<std::string_view> s = text::SplitList(value);
      if (s.size() != 2 || sign(s[0]) == 0 || sign(s[1]) == 0) {
        return field + ": expected S1,S2 with signs 1 or -1, got '" + value + "'";
      }
      mode.working = {sign(s[0]), sign(s[1])};
      mode.assembly = 0;
    } else {
      const int a = sign(value);
      if (a == 0) return field + ": expected 1 or -1, got '" + value + "'";
      if (m == kSerial) {
        mode.posture = a;
      } else {
        mode.working = {0, 0};
        mode.assembly = a;
      }
    }
    if (!session_.SendMode(m, mode)) return session_.side(m).mode_refusal;
    return std::nullopt;
  }
  if (field == "serial.compare" || field == "fivebar.compare") {
    if (value != "on" && value != "off") return field + ": expected on or off, got '" + value + "'";
    session_.SetCompare(field == "serial.compare" ? kSerial : kFiveBar, value == "on");
    return std::nullopt;
  }
  // The names before the parameter table (serial.K, serial.limit1_deg, ...): the error names the key.
  if (auto renamed = scenes::RenamedKeyError(field)) return *renamed;
  const auto ref = scenes::ParseParamKey(field);
  if (!ref) {
    return "unknown parameter '" + field + "' (expected a key of the scene file, e.g. " +
           std::string(scenes::RowOf(mech::ParamId::kLength, 0, engine::MechanismKind::kSerial)->key) + " or " +
           std::string(scenes::KeyOf(mech::ParamId::kCouplerStiffness)) + ", or evaluation.results, evaluation.participant, device.stylus, MECH.compare, serial.posture, "
           "fivebar.working_mode, fivebar.assembly_mode)";
  }
  return SetParamText(*ref->row, ref->index, value, linkage);
}

std::optional<std::string> App::SetParamText(const scenes::ParamRow& row, int index, const std::string& value,
                                             int linkage) {
  // A linkage's own row sets that linkage; a simulation.* row the one named, or both (as a scene does).
  int first = kSerial, last = kFiveBar;
  if (row.scope != scenes::ParamScope::kBoth) {
    first = last = row.scope == scenes::ParamScope::kSerial ? kSerial : kFiveBar;
    if (linkage >= 0 && linkage != first) {
      return std::string(row.key) + ": a parameter of the " + (first == kSerial ? "serial arm" : "five-bar") +
             ", not of the " + (linkage == kSerial ? "serial arm" : "five-bar");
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
const char* const kTabNames[kTabCount] = {"Serial arm", "Five-bar", "Device", "Evaluation", "View"};
}  // namespace

void App::NoteHeader(const char* name, double x0, double y0, double x1, double y1, bool inside) {
  const char* tab = kTabNames[current_tab_];
  for (PanelHeader& h : panel_headers_) {
    if (h.name == name && (h.name == "Study case" || h.tab == tab)) {
      if (!h.inside || inside) h.rect = {x0, y0, x1, y1};
      h.inside = h.inside || inside;
      return;
    }
  }
  panel_headers_.push_back({std::string(std::strcmp(name, "Study case") == 0 ? "" : tab), name, {x0, y0, x1, y1}, inside});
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
      if (!ImGui::BeginTabItem(kTabNames[t], nullptr, flags)) continue;
      current_tab_ = t;
      if (t == kSerial || t == kFiveBar) {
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
        EvaluationPanel e{eval_->trials,       eval_->running ? &eval_->current : nullptr,
                          eval_->abandoned,    options_.participant,
                          participant_edit_,   results_path_edit_,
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
  ImGui::TextWrapped("%s", session.scene().title.empty() ? session.scene().path.c_str() : session.scene().title.c_str());
  const std::string preview = session.current_case() >= 0 ? session.scene().cases[static_cast<std::size_t>(session.current_case())].name : "(none)";
  if (ImGui::BeginCombo("case", preview.c_str())) {
    for (std::size_t i = 0; i < session.scene().cases.size(); ++i) {
      const scenes::StudyCase& c = session.scene().cases[i];
      const std::string label = c.name + (c.mechanism == engine::MechanismKind::kSerial ? "  (serial)" : "  (five-bar)");
      if (ImGui::Selectable(label.c_str(), static_cast<int>(i) == session.current_case())) session.SelectCase(static_cast<int>(i));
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

void PanelParameters(PanelUi& ui, const Side& s) {
  const int m = s.index;
  if (!Header(ui, "Parameters", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::PushID(m);
  const std::string prefix = s.IsSerial() ? "serial." : "fivebar.";
  static constexpr const char* kSerialLengths[] = {"l1", "l2"};
  static constexpr const char* kFiveBarLengths[] = {"l0", "l1", "l2", "l3", "l4"};
  for (const char* length : s.IsSerial() ? std::span<const char* const>(kSerialLengths)
                                         : std::span<const char* const>(kFiveBarLengths)) {
    ui.ParamWidget(m, prefix + length);
  }
  // Masses go to the loop directly (the engine validates them).
  const int links = s.IsSerial() ? 2 : 4;
  for (int i = 0; i < links; ++i) ui.ParamWidget(m, prefix + "masses", i);
  for (int j = 0; j < 2; ++j) {
    ImGui::PushID(j);
    ui.ParamWidget(m, prefix + (j == 0 ? "theta1_limits" : "theta2_limits"));
    ImGui::PopID();
  }
  ui.ParamWidget(m, prefix + "limit_margin");
  ImGui::PopID();
}

void PanelKinematics(PanelUi& ui, Session& session, Side& s) {
  const int m = s.index;
  if (!Header(ui, "Direct and inverse kinematics")) return;
  ImGui::PushID(100 + m);
  const engine::StepOutput& st = s.snap.step;
  if (s.dk_follow) s.dk_deg = {Deg(st.q.x()), Deg(st.q.y())};
  bool moved = ImGui::SliderFloat(s.IsSerial() ? "theta1 [deg]" : "theta1 (A1) [deg]", &s.dk_deg[0], -180.f, 180.f, "%.1f");
  moved |= ImGui::SliderFloat(s.IsSerial() ? "theta2 [deg] (rel.)" : "theta2 (A2) [deg]", &s.dk_deg[1], -180.f, 180.f, "%.1f");
  const Eigen::Vector2d q(Rad(s.dk_deg[0]), Rad(s.dk_deg[1]));
  if (moved) {
    s.dk_follow = false;
    s.loop->Send(haptics::Command::ResetJoints(q, s.mode.assembly));
  }
  if (ImGui::IsItemDeactivated()) s.dk_follow = true;
  if (s.IsSerial()) {
    const Eigen::Vector2d p = mech::EndEffectorPosition(*mech::AsSerial(s.params.linkage), q);
    ImGui::Text("E = (%.4f, %.4f) m   det J = %.5f m^2", p.x(), p.y(), mech::JacobianDeterminant(*mech::AsSerial(s.params.linkage), q));
  } else {
    const auto both = mech::SolveDirectBoth(*mech::AsFiveBar(s.params.linkage), q);
    for (int a = 0; a < 2; ++a) {
      if (both[static_cast<std::size_t>(a)]) {
        const mech::FiveBarConfig& c = *both[static_cast<std::size_t>(a)];
        const Eigen::Vector2d p = mech::EndEffectorPosition(*mech::AsFiveBar(s.params.linkage), c);
        ImGui::TextWrapped("assembly %+d: E (%.4f, %.4f) m, t3 %.1f, t4 %.1f deg", a == 0 ? 1 : -1, p.x(), p.y(),
                           Deg(c.theta3), Deg(c.theta4));
      } else {
        ImGui::Text("assembly %+d: cannot assemble", a == 0 ? 1 : -1);
      }
    }
  }
  ImGui::Separator();
  ImGui::InputFloat2("point [m]", s.ik_point.data(), "%.4f");
  const Eigen::Vector2d p(s.ik_point[0], s.ik_point[1]);
  if (!std::isfinite(p.x()) || !std::isfinite(p.y())) ErrorText("the point must be finite");
  int count = 0;
  if (s.IsSerial()) {
    const auto both = mech::SolveInverseBoth(*mech::AsSerial(s.params.linkage), p);
    for (int i = 0; i < 2; ++i) {
      if (!both[static_cast<std::size_t>(i)]) continue;
      ++count;
      const Eigen::Vector2d& qi = *both[static_cast<std::size_t>(i)];
      char label[96];
      std::snprintf(label, sizeof label, "posture %+d: (%.1f, %.1f) deg##ik%d", i == 0 ? 1 : -1, Deg(qi.x()), Deg(qi.y()), i);
      if (ImGui::RadioButton(label, s.ik_pick == i)) {
        s.ik_pick = i;
        engine::Mode mode = s.mode;
        mode.posture = i == 0 ? 1 : -1;
        session.SendReset(m, p, mode);
      }
    }
  } else {
    const auto all = mech::SolveInverseAll(*mech::AsFiveBar(s.params.linkage), p);
    for (int i = 0; i < 4; ++i) {
      if (!all[static_cast<std::size_t>(i)]) continue;
      ++count;
      const mech::FiveBarConfig& c = *all[static_cast<std::size_t>(i)];
      const mech::WorkingMode wm = mech::kWorkingModes[static_cast<std::size_t>(i)];
      char label[128];
      std::snprintf(label, sizeof label, "(%c,%c): t1 %.1f, t2 %.1f deg, asm %+d##ik%d", wm.s1 > 0 ? '+' : '-',
                    wm.s2 > 0 ? '+' : '-', Deg(c.theta1),
                    Deg(c.theta2), mech::AssemblyMode(c), i);
      if (ImGui::RadioButton(label, s.ik_pick == i)) {
        s.ik_pick = i;
        engine::Mode mode = s.mode;
        mode.working = wm;
        mode.assembly = mech::AssemblyMode(c);
        session.SendReset(m, p, mode);
      }
    }
  }
  if (count == 0) ImGui::TextDisabled("no inverse solution at this point");
  ImGui::PopID();
}

void PanelDefiners(PanelUi& ui, const Side& s) {
  const int m = s.index;
  if (!Header(ui, "Boundary definers and plots")) return;
  ImGui::PushID(200 + m);
  const engine::StepOutput& st = s.snap.step;
  if (s.IsSerial()) {
    ImGui::Text("index_j = |sin theta2| = %.3f   limit index = %.3f", st.index_j, st.limit_index);
  } else {
    ImGui::Text("index_a = %.3f  index_b = %.3f  limit index = %.3f", st.index_a, st.index_b, st.limit_index);
  }
  ImGui::Text("definers: inside %.3f  outside %.3f  composed %.3f", st.definers.inside, st.definers.outside,
              st.definers.composed);
  ImGui::Text("active (%s): d = %.3f   F(d) = %.3f N", kRenderingNames[static_cast<int>(s.params.rendering)], st.definer,
              st.friction_magnitude);
  // Paper Fig. 3: the joint-limit index of each limited joint against its angle, the live angle in red.
  const auto& limits = mech::Limits(s.params.linkage);
  const double margin = mech::LimitMargin(s.params.linkage);
  constexpr int kPlotPoints = 121;
  static float values[kPlotPoints];
  bool any = false;
  for (int jnt = 0; jnt < 2; ++jnt) {
    const mech::JointLimit& lim = limits[static_cast<std::size_t>(jnt)];
    if (!lim.enabled) continue;
    any = true;
    const double lo = lim.min - 2 * margin, hi = lim.max + 2 * margin;
    for (int i = 0; i < kPlotPoints; ++i) {
      const double q = lo + (hi - lo) * i / (kPlotPoints - 1);
      values[i] = static_cast<float>(mech::JointLimitIndex(q, lim, margin));
    }
    char title[96], x_name[48];
    std::snprintf(title, sizeof title, "Fig. 3, joint %d: limit index [-], limit [%.0f, %.0f] deg", jnt + 1, Deg(lim.min),
                  Deg(lim.max));
    std::snprintf(x_name, sizeof x_name, "theta%d [deg]", jnt + 1);
    PlotAxes ax;
    ax.title = title;
    ax.x_name = x_name;
    ax.x_min = Deg(lo);
    ax.x_max = Deg(hi);
    ax.y_min = 0;
    ax.y_max = 1;
    const double q_live = mech::UnwrapIntoRange(jnt == 0 ? st.q.x() : st.q.y(), lim);
    const PlotMark marks[] = {{Deg(lim.min), IM_COL32(51, 217, 255, 255), true, nullptr},
                              {Deg(lim.max), IM_COL32(51, 217, 255, 255), true, nullptr},
                              {Deg(q_live), IM_COL32(255, 80, 80, 255), false, "now"}};
    PlotWithAxes(jnt == 0 ? "fig3_1" : "fig3_2", values, ax, marks);
  }
  if (!any) ImGui::TextDisabled("Fig. 3: no joint limit set (the limit index is 0 everywhere)");
  // Paper Fig. 11: F(d) with the factors f2 < f1 and the constant c; the live definer in red.
  static float force[kPlotPoints];
  for (int i = 0; i < kPlotPoints; ++i) {
    force[i] = static_cast<float>(mech::FrictionMagnitude(s.params.friction, static_cast<double>(i) / (kPlotPoints - 1)));
  }
  char title[96];
  std::snprintf(title, sizeof title, "Fig. 11: friction F(d) [N], c %.2f N, f2 %.2f, f1 %.2f", s.params.friction.c,
                s.params.friction.f2, s.params.friction.f1);
  PlotAxes ax;
  ax.title = title;
  ax.x_name = "boundary definer d [-]";
  ax.x_min = 0;
  ax.x_max = 1;
  ax.x_ticks = 6;
  ax.x_format = "%.1f";
  ax.y_min = 0;
  ax.y_max = std::max(1e-3, s.params.friction.c * 1.1);
  ax.y_format = "%.2f";
  const PlotMark marks[] = {{s.params.friction.f2, IM_COL32(200, 200, 120, 255), true, "f2"},
                            {s.params.friction.f1, IM_COL32(200, 200, 120, 255), true, "f1"},
                            {std::clamp(st.definer, 0.0, 1.0), IM_COL32(255, 80, 80, 255), false, nullptr}};
  PlotWithAxes("fig11", force, ax, marks);
  ImGui::PopID();
}

void PanelFriction(PanelUi& ui, const Side& s) {
  const int m = s.index;
  if (ui.open_friction()) ImGui::SetNextItemOpen(true);
  if (!Header(ui, "Friction and force rendering")) return;
  if (ui.open_friction()) ImGui::SetScrollHereY(0.0f);
  ImGui::PushID(300 + m);
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kFrictionC));
  // The c that is rendered: the scene's, or fitted into the device's force envelope (never clipped).
  // With the mouse no force reaches the hand: the friction is the cursor's lag (pseudo-haptics).
  std::string rendered = "rendered on the ";
  rendered += haptics::ToString(s.snap.device);
  rendered += ": ";
  rendered += s.snap.device == haptics::DeviceKind::kMouse
                  ? "pseudo-haptic friction, no force: the cursor lags the pointer in proportion to F(d) / c"
                  : haptics::Describe(s.snap.friction_fit);
  ImGui::TextWrapped("%s", rendered.c_str());
  NoteLine(ui, rendered);
  ImGui::Text("felt law: c %.3g N, fit scale %.3g", s.snap.friction_fit.c_rendered, s.snap.friction_fit.scale());
  // The constraint first: at a stop or rim the coupler's reaction gets the envelope, the friction the rest.
  if (s.snap.step.friction_squeezed) {
    char line[160];
    std::snprintf(line, sizeof line, "friction squeezed: the wall is served first (%.2f N of F(d) = %.2f N)",
                  s.snap.step.f_friction_W.norm(), s.snap.step.friction_magnitude);
    ErrorText(line);
    NoteLine(ui, line);
  }
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kFrictionF1));
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kFrictionF2));
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kRendering));
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kFrictionStiffness));
  ImGui::PopID();
}

void PanelModes(PanelUi& ui, Session& session, const Side& s) {
  const int m = s.index;
  if (!Header(ui, "Posture / working mode / assembly mode", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::PushID(400 + m);
  const engine::Mode& live = s.snap.step.mode;
  engine::Mode mode = s.mode;
  bool changed = false;
  if (s.IsSerial()) {
    changed |= ImGui::RadioButton("posture +1", &mode.posture, 1);
    ImGui::SameLine();
    changed |= ImGui::RadioButton("posture -1", &mode.posture, -1);
    ImGui::Text("live posture %+d", live.posture);
  } else {
    // A working mode takes the assembly mode its solution has at E; an assembly mode, the working mode that
    // has it there (Session::SendMode). Beside each: what it would be here, or that it cannot be taken.
    int wm = mech::WorkingModeIndex(mode.working);
    const char* names[] = {"(+,+)", "(+,-)", "(-,+)", "(-,-)"};
    const std::vector<engine::Mode> here = ReachableModes(s.params, s.snap.step.p_WE);
    for (int i = 0; i < 4; ++i) {
      if (i > 0) ImGui::SameLine();
      if (ImGui::RadioButton(names[i], &wm, i)) {
        mode.working = mech::kWorkingModes[static_cast<std::size_t>(i)];
        mode.assembly = 0;
        changed = true;
      }
    }
    int assembly = mode.assembly;
    const bool plus = ImGui::RadioButton("assembly +1", &assembly, 1);
    ImGui::SameLine();
    const bool minus = ImGui::RadioButton("assembly -1", &assembly, -1);
    if (plus || minus) {
      if (assembly != mode.assembly) {
        mode.working = {0, 0};
        mode.assembly = assembly;
        changed = true;
      }
    }
    std::string options = "here:";
    for (int i = 0; i < 4; ++i) {
      const mech::WorkingMode& w = mech::kWorkingModes[static_cast<std::size_t>(i)];
      const auto it = std::find_if(here.begin(), here.end(), [&](const engine::Mode& h) { return h.working == w; });
      char item[32];
      std::snprintf(item, sizeof item, " %s %s", names[i], it == here.end() ? "--" : it->assembly > 0 ? "asm +1" : "asm -1");
      options += item;
    }
    ImGui::TextDisabled("%s", options.c_str());
    ImGui::Text("live: %s", ModeName(false, live).c_str());
  }
  if (changed) session.SendMode(m, mode);
  if (!s.mode_refusal.empty()) ErrorText(s.mode_refusal);
  if (!s.notice.empty() && s.notice != s.mode_refusal) ErrorText(s.notice);
  ImGui::PopID();
}

void PanelBehaviour(PanelUi& ui, const Side& s) {
  const int m = s.index;
  if (!Header(ui, "Behaviour and coupler")) return;
  ImGui::PushID(500 + m);
  const std::string prefix = s.IsSerial() ? "serial." : "fivebar.";
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kBehaviour));
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kCouplerStiffness));
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kCouplerDamping));
  ui.ParamWidget(m, prefix + "joint_damping");
  ui.ParamWidget(m, prefix + "joint_friction");
  ui.ParamWidget(m, scenes::KeyOf(mech::ParamId::kDt));
  ImGui::Text("loop gap %.2e m   %s%s", s.snap.step.loop_gap, s.snap.step.at_limit ? "at a stop  " : "",
              s.snap.step.clamped ? "clamped" : "");
  ImGui::PopID();
}

void PanelDevice(PanelUi& ui, Session& session, const std::string& haply_port) {
  if (!Header(ui, "Device", ImGuiTreeNodeFlags_DefaultOpen)) return;
  // The force device by its own kind: the OpenHaptics stylus or the Haply.
  const std::string dev = session.stylus() ? std::string(haptics::ToString(session.stylus()->kind())) : std::string("stylus");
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
      ImGui::TextWrapped("coupler K %.0f -> %.0f N/m, friction spring %.0f N/m: felt at %.0f N/m, half the %s%s "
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
      ImGui::TextWrapped("%s: mouse, %s; pseudo-haptic friction: the cursor lags by F(d) / c = %.2f", sp->IsSerial() ? "serial" : "five-bar",
                         sn.engaged ? "held" : "free", sn.friction_ratio);
      continue;
    }
    ImGui::Text("%s: %s, %s, %s, |f| %.2f N", sp->IsSerial() ? "serial" : "five-bar",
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
      std::snprintf(line, sizeof line, "  envelope limit %.2f N; friction c %.2f N (the scene's %.2f N fitted into the envelope)",
                    sn.force_limit, sn.friction_fit.c_rendered, sn.friction_fit.c_scene);
      ImGui::TextWrapped("%s", line);
      std::string noted = sp->IsSerial() ? "serial:" : "five-bar:";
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
      ImGui::TextUnformatted(t.mechanism == mech::MechanismKind::kSerial ? "serial" : "5-bar");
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
  ImGui::TextWrapped("left: catch and drag E; right: rotate; middle / wheel: zoom. The legends in the view say "
                     "what each colour and line means.");
}

void PanelRates(PanelUi& ui, const Session& session, double graphics_rate_hz,
                const std::vector<double>& frame_build_times) {
  if (!Header(ui, "Rates", ImGuiTreeNodeFlags_DefaultOpen)) return;
  const double last_ms = frame_build_times.empty() ? 0 : 1e3 * frame_build_times.back();
  ImGui::Text("graphics %.1f Hz, frame build %.2f ms", graphics_rate_hz, last_ms);
  for (const auto& sp : session.sides()) {
    const haptics::LoopStats& st = sp->snap.stats;
    ImGui::Text("servo %s: %.1f Hz, overruns %llu, %.2fx real time", sp->IsSerial() ? "serial" : "five-bar",
                session.ServoRates()[static_cast<std::size_t>(sp->index)], static_cast<unsigned long long>(st.overruns),
                st.realtime_factor);
  }
}

}  // namespace kinhaptics::gui
