// The compare ghost in the GUI: the toggle per mechanism, the translucent linkage of the other behaviour
// (the servo loop steps it from the same proxy: haptics/compare_ghost.h), the live distance between the two
// end-effectors, and the ghost's trial, recorded next to the user's.
#include <imgui.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "app_state.h"
#include "draw.h"
#include "kinhaptics/haptics/compare_ghost.h"
#include "panels.h"

namespace kinhaptics::gui {
namespace {

// The ghost: a cyan outline above the solid links, so that it reads over both the links and the maps.
constexpr Rgba kGhostColour{0.45f, 0.90f, 1.00f, 0.70f};
constexpr double kGhostZ = kLinkZ + 2 * kLinkHeight + 0.004;  // above the links' tops [m]
constexpr double kGhostWidth = 0.008;                         // [m]
constexpr ImU32 kGhostText = IM_COL32(115, 230, 255, 255);

const char* BehaviourName(engine::Behaviour b) { return b == engine::Behaviour::kKinematic ? "kinematic" : "dynamic"; }

// |E - ghost E| [m].
double CompareDistance(const Session::Side& s) { return (s.snap.step.p_WE - s.snap.ghost.p_WE).norm(); }

}  // namespace

void PanelCompare(Session& session, const Session::Side& s) {
  ImGui::PushID(700 + s.index);
  const engine::Behaviour other = haptics::Other(s.params.behaviour);
  char label[96];
  std::snprintf(label, sizeof label, "compare: ghost of the %s behaviour", BehaviourName(other));
  bool on = s.compare;
  if (ImGui::Checkbox(label, &on)) session.SetCompare(s.index, on);
  if (s.snap.compare) {
    ImGui::TextColored(ImVec4(0.45f, 0.90f, 1.0f, 1.0f), "E (%s) to ghost E (%s): %.1f mm",
                       BehaviourName(s.params.behaviour), BehaviourName(other), 1e3 * CompareDistance(s));
  } else if (s.compare) {
    ImGui::TextDisabled("ghost not running (yet): the loop's notice says why when it cannot");
  }
  ImGui::PopID();
}

void App::DrawCompareGhost(const Side& s) {
  if (!s.snap.compare) return;
  const engine::StepOutput& g = s.snap.ghost;
  DrawLinkageGhost(frame_.transparent, s.snap.params.linkage, Configuration(g), s.offset, kGhostWidth, kGhostZ,
                   kGhostColour, 1.6 * kGhostWidth);
  // The gap between the two end-effectors.
  frame_.transparent.AddSegment(s.offset + s.snap.step.p_WE, s.offset + g.p_WE, 0.3 * kGhostWidth, kGhostZ,
                                {1.0f, 1.0f, 1.0f, 0.8f});
}

void App::DrawCompareLabel(const Side& s, ImDrawList* dl) {
  if (!s.snap.compare) return;
  const auto px = frame_.camera.Project(frame_.view, At(ToWorld(s.index, s.snap.ghost.p_WE), kGhostZ));
  if (!px) return;
  char text[96];
  std::snprintf(text, sizeof text, "%s ghost  %.1f mm", BehaviourName(haptics::Other(s.snap.params.behaviour)),
                1e3 * CompareDistance(s));
  const ImVec2 size = ImGui::CalcTextSize(text);
  // Above and left of the ghost E (the linkages and the map lie below it in the default view), else the
  // nearest free spot; outlined so that it reads over the map.
  std::vector<Eigen::Vector2d> offsets{{-size.x - 10, -size.y - 14}};
  for (const Eigen::Vector2d& o : LabelLayout::Around(size.x, size.y, 14)) offsets.push_back(o);
  const Eigen::Vector2d a = layout_.Place("ghost", text, *px, size.x, size.y, offsets, 1.0);
  const ImVec2 at(static_cast<float>(a.x()), static_cast<float>(a.y()));
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      if (dx != 0 || dy != 0)
        dl->AddText(ImVec2(at.x + static_cast<float>(dx), at.y + static_cast<float>(dy)), IM_COL32(8, 8, 10, 255),
                    text);
    }
  }
  dl->AddText(at, kGhostText, text);
}

void App::UpdateCompareTrial(const haptics::TickSample& tick, CompareTrialStep step) {
  Evaluation& ev = *eval_;
  if (step == CompareTrialStep::kStart) {
    ev.ghost_running = tick.compare;
    if (!ev.ghost_running) return;
    ev.ghost = ev.current;
    ev.ghost.behaviour = haptics::Other(ev.current.behaviour);
    ev.ghost.ghost = true;
    ev.ghost_recorder.Start(tick.time, tick.ghost_p_WE);  // the catch: the user's trial starts now too
    ev.ghost_reached_s = -1;
    return;
  }
  if (!ev.ghost_running) return;
  if (!tick.compare) {  // switched off mid-trial: its trial is not a whole one
    ev.ghost_running = false;
    return;
  }
  Trial& t = ev.ghost;
  const scenes::StudyCase& c = session_.scene().cases[static_cast<std::size_t>(session_.current_case())];
  const Eigen::Vector2d p = tick.ghost_p_WE;
  if (ev.ghost_reached_s < 0) {
    // What it would have sent: the ghost's force on the proxy.
    ev.ghost_recorder.AddMotion(tick.time, p, tick.ghost_definer, tick.ghost_force);
    static_cast<evaluation::TrialMetrics&>(t) = ev.ghost_recorder.metrics();
    if ((p - c.p_WTarget).norm() <= c.catch_radius) ev.ghost_reached_s = t.time_s;
  }
  if (step == CompareTrialStep::kEnd) {
    t.reached = ev.ghost_reached_s >= 0;
    RecordTrial(t);
    ev.ghost_running = false;
  }
}

nlohmann::json App::CompareStatus(const Side& s) const {
  nlohmann::json j = {{"on", s.snap.compare}, {"requested", s.compare}};
  if (s.snap.compare) {
    const auto px = frame_.camera.Project(frame_.view, At(ToWorld(s.index, s.snap.ghost.p_WE), kGhostZ));
    j["behaviour"] = BehaviourName(haptics::Other(s.snap.params.behaviour));
    j["ghost_p_WE"] = {s.snap.ghost.p_WE.x(), s.snap.ghost.p_WE.y()};
    j["ghost_px"] = px ? nlohmann::json::array({px->x(), px->y()}) : nlohmann::json();
    j["ghost_assembly"] = s.snap.ghost.mode.assembly;
    j["assembly"] = s.snap.step.mode.assembly;
    j["distance_m"] = CompareDistance(s);
  }
  return j;
}

}  // namespace kinhaptics::gui
