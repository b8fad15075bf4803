// A mechanism's own panels (paper section 4.1, Fig. 10): parameters, direct and inverse kinematics, definers
// and their plots (Fig. 3, Fig. 11), friction, modes, behaviour. Angles are shown in degrees (the _deg
// variables) and stored in radians.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "kinhaptics/mechanisms/fast_kinematics.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/scenes/params.h"
#include "mode_check.h"
#include "panel_items.h"
#include "panels.h"
#include "plot.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;

namespace {

const char* kRenderingNames[] = {"inside", "outside", "composed"};

}  // namespace

using panel_items::Deg;
using panel_items::ErrorText;
using panel_items::Header;
using panel_items::NoteLine;
using panel_items::Rad;
using Side = Session::Side;

void PanelParameters(PanelUi& ui, const Side& s) {
  const int m = s.index;
  if (!Header(ui, "Parameters", ImGuiTreeNodeFlags_DefaultOpen)) return;
  ImGui::PushID(m);
  const std::string prefix = std::string(mech::ToString(s.kind())) + ".";
  for (const std::string_view length : mech::LengthNames(s.kind())) ui.ParamWidget(m, prefix + std::string(length));
  // Masses go to the loop directly (the engine validates them).
  for (int i = 0; i < mech::LinkCount(s.kind()); ++i) ui.ParamWidget(m, prefix + "masses", i);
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
  // The actuated joints as each mechanism names them (serial theta2 is relative to link 1).
  static constexpr const char* kSliders[2][2] = {{"theta1 [deg]", "theta2 [deg] (rel.)"},
                                                 {"theta1 (A1) [deg]", "theta2 (A2) [deg]"}};
  const auto* sliders = kSliders[mech::Index(s.kind())];
  bool moved = ImGui::SliderFloat(sliders[0], &s.dk_deg[0], -180.f, 180.f, "%.1f");
  moved |= ImGui::SliderFloat(sliders[1], &s.dk_deg[1], -180.f, 180.f, "%.1f");
  const Eigen::Vector2d q(Rad(s.dk_deg[0]), Rad(s.dk_deg[1]));
  if (moved) {
    s.dk_follow = false;
    s.loop->Send(haptics::Command::ResetJoints(q, s.mode.assembly));
  }
  if (ImGui::IsItemDeactivated()) s.dk_follow = true;
  if (const mech::SerialArm* arm = mech::AsSerial(s.params.linkage)) {
    const Eigen::Vector2d p = mech::EndEffectorPosition(*arm, q);
    ImGui::Text("E = (%.4f, %.4f) m   det J = %.5f m^2", p.x(), p.y(), mech::JacobianDeterminant(*arm, q));
  } else {
    const mech::FiveBar& fb = *mech::AsFiveBar(s.params.linkage);
    const auto both = mech::SolveDirectBoth(fb, q);
    for (int a = 0; a < 2; ++a) {
      if (both[static_cast<std::size_t>(a)]) {
        const mech::FiveBarConfig& c = *both[static_cast<std::size_t>(a)];
        const Eigen::Vector2d p = mech::EndEffectorPosition(fb, c);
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
  // Each mode's inverse solution at the point; a click puts E there in that mode.
  int count = 0;
  const mech::MechanismKind kind = s.kind();
  for (int i = 0; i < mech::ModeCount(kind); ++i) {
    engine::Mode mode = mech::ModeOfIndex(kind, i);
    const auto qi = mech::SolveInverse(s.params.linkage, p, mode);
    if (!qi) continue;
    ++count;
    mode.assembly = mech::ModeSign(std::sin((*qi)[3] - (*qi)[2]));  // the serial arm's (0, 0) keeps +1
    char label[128];
    if (kind == mech::MechanismKind::kSerial) {
      std::snprintf(label, sizeof label, "posture %+d: (%.1f, %.1f) deg##ik%d", mode.posture, Deg((*qi)[0]),
                    Deg((*qi)[1]), i);
    } else {
      std::snprintf(label, sizeof label, "(%c,%c): t1 %.1f, t2 %.1f deg, asm %+d##ik%d",
                    mode.working.s1 > 0 ? '+' : '-', mode.working.s2 > 0 ? '+' : '-', Deg((*qi)[0]), Deg((*qi)[1]),
                    mode.assembly, i);
    }
    if (ImGui::RadioButton(label, s.ik_pick == i)) {
      s.ik_pick = i;
      session.SendReset(m, p, mode);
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
  if (mech::IsSerial(s.params.linkage)) {
    ImGui::Text("index_j = |sin theta2| = %.3f   limit index = %.3f", st.index_j, st.limit_index);
  } else {
    ImGui::Text("index_a = %.3f  index_b = %.3f  limit index = %.3f", st.index_a, st.index_b, st.limit_index);
  }
  ImGui::Text("definers: inside %.3f  outside %.3f  composed %.3f", st.definers.inside, st.definers.outside,
              st.definers.composed);
  ImGui::Text("active (%s): d = %.3f   F(d) = %.3f N", kRenderingNames[static_cast<int>(s.params.rendering)],
              st.definer, st.friction_magnitude);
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
    std::snprintf(title, sizeof title, "Fig. 3, joint %d: limit index [-], limit [%.0f, %.0f] deg", jnt + 1,
                  Deg(lim.min), Deg(lim.max));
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
    force[i] =
        static_cast<float>(mech::FrictionMagnitude(s.params.friction, static_cast<double>(i) / (kPlotPoints - 1)));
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
  if (mech::IsSerial(s.params.linkage)) {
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
      std::snprintf(item, sizeof item, " %s %s", names[i],
                    it == here.end()   ? "--"
                    : it->assembly > 0 ? "asm +1"
                                       : "asm -1");
      options += item;
    }
    ImGui::TextDisabled("%s", options.c_str());
    ImGui::Text("live: %s", mech::ModeText(s.kind(), live).c_str());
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
  const std::string prefix = std::string(mech::ToString(s.kind())) + ".";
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

}  // namespace kinhaptics::gui
