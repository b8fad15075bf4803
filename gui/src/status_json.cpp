// The status written next to a screenshot (JSON): what the screenshot checker reads of the frame just built.
#include <imgui.h>
#include <imgui_internal.h>  // the windows of the frame: is a tooltip among them
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

#include "app_state.h"
#include "draw.h"

namespace kinhaptics::gui {
namespace {

// The mode's own fields for this mechanism: serial {"posture"}; five-bar {"working", "assembly"}.
nlohmann::json ModeJson(mech::MechanismKind kind, const engine::Mode& mode) {
  if (kind == mech::MechanismKind::kSerial) return {{"posture", mode.posture}};
  return {{"working", {mode.working.s1, mode.working.s2}}, {"assembly", mode.assembly}};
}

// The geometry's lengths as the status JSON lists them: serial [l1, l2]; five-bar [l0, l1, l2, l3, l4].
nlohmann::json LengthsJson(const mech::Linkage& l) {
  const std::span<const double> lengths = mech::GeometryLengths(l);
  return nlohmann::json(std::vector<double>(lengths.begin(), lengths.end()));
}

}  // namespace

std::vector<std::string> App::VisibleErrors() const {
  std::vector<std::string> out;
  if (!session_.scene_error().empty()) out.push_back(session_.scene_error());
  if (!results_error_.empty()) out.push_back(results_error_);
  if (!session_.device_error().empty()) out.push_back(session_.device_error());
  for (const auto& sp : session_.sides()) {
    if (!sp->input_error.empty()) out.push_back(sp->input_error);
    if (!sp->mode_refusal.empty()) out.push_back(sp->mode_refusal);
  }
  // One entry per error shown: the same text said in two places (under a widget and in the modes panel) is
  // one error.
  std::vector<std::string> unique;
  for (const std::string& e : out) {
    if (std::find(unique.begin(), unique.end(), e) == unique.end()) unique.push_back(e);
  }
  return unique;
}

std::string App::StatusJson() const {
  using nlohmann::json;
  auto rgb = [](const Rgba& c) {
    return json::array({std::lround(c.r * 255), std::lround(c.g * 255), std::lround(c.b * 255)});
  };
  json j;
  j["frames"] = frame_index_;
  j["graphics_rate_hz"] = graphics_rate_hz_;  // smoothed over the last frames
  j["graphics_rate_mean_hz"] =
      frame_index_ > 1 && last_now_s_ > first_now_s_ ? (frame_index_ - 1) / (last_now_s_ - first_now_s_) : 0.0;
  j["script_clock_s"] = script_clock_;
  j["scene"] = session_.scene().path;
  j["case"] = session_.current_case() >= 0
                  ? session_.scene().cases[static_cast<std::size_t>(session_.current_case())].name
                  : "";
  j["case_mechanism"] = session_.current_case() >= 0
                            ? std::string(engine::ToString(
                                  session_.scene().cases[static_cast<std::size_t>(session_.current_case())].mechanism))
                            : "";
  {
    json st = {{"found", session_.stylus_found()}, {"status", session_.stylus_status()}};
    if (session_.stylus())
      st["kind"] = std::string(haptics::ToString(session_.stylus()->kind()));  // "stylus" or "haply"
    if (session_.stylus_found()) {
      const Side& s = session_.side(session_.stylus_side());
      const haptics::WorkspaceMapping map = session_.StylusMapping(s);
      st["side"] = std::string(mech::ToString(s.kind()));
      st["scale"] = map.scale;
      st["offset_W"] = {map.offset_W.x(), map.offset_W.y()};
      st["max_scene_stiffness"] = haptics::MaxSceneStiffness(map, session_.stylus()->info());
      st["loop_device"] = std::string(haptics::ToString(s.snap.device));
      st["loop_coupler_stiffness"] = s.snap.params.coupler.stiffness;
      st["loop_friction_stiffness"] = s.snap.params.friction_stiffness;
      st["p_WProxy"] = {s.snap.p_WProxy.x(), s.snap.p_WProxy.y()};
      st["f_D_sent"] = {s.snap.f_D_sent.x(), s.snap.f_D_sent.y(), s.snap.f_D_sent.z()};
      st["forces_paused"] = s.snap.notice == haptics::Notice::kForcesPaused;  // the banner is shown
      st["notice"] = s.snap.message;
    }
    j["stylus"] = st;
  }
  {
    // A tooltip drawn this frame (a widget hovered): a screenshot should show none.
    bool tooltip = false;
    if (const ImGuiContext* g = ImGui::GetCurrentContext()) {
      for (const ImGuiWindow* w : g->Windows) tooltip |= (w->Flags & ImGuiWindowFlags_Tooltip) != 0 && w->Active;
    }
    j["tooltip_shown"] = tooltip;
  }
  {
    json trials = json::array();
    for (const Trial& t : eval_->trials) {
      trials.push_back({{"case", t.case_name},
                        {"mechanism", std::string(mech::ToString(t.mechanism))},
                        {"behaviour", std::string(engine::ToString(t.behaviour))},
                        {"ghost", t.ghost},
                        {"device", std::string(haptics::ToString(t.device))},
                        {"reached", t.reached},
                        {"time_s", t.time_s}});
    }
    j["trials"] = trials;
  }
  j["results_path"] = options_.results_path;
  j["participant"] = options_.participant;
  j["trials_recorded"] = eval_->trials.size();
  j["trial_abandoned"] = eval_->abandoned;
  j["trials_abandoned"] = eval_->abandoned_count;
  j["refusal_rgb"] = rgb(kRefusalBackground);
  j["help_shown"] = view_.help;
  j["undo_depth"] = undo_.size();
  j["undo_status"] = undo_status_;
  j["names_shown"] = view_.names;
  j["all_case_points"] = view_.case_points;
  {
    json labels = json::array();
    for (const CaseLabel& l : case_labels_)
      labels.push_back({{"text", l.text}, {"rect", l.rect}, {"rgb", rgb(l.colour)}});
    j["case_labels"] = labels;
  }
  j["camera"] = {{"distance", frame_.camera.distance},
                 {"yaw", frame_.camera.yaw},
                 {"pitch", frame_.camera.pitch},
                 {"touched", camera_touched_}};
  j["view"] = {
      {"x", frame_.view.x}, {"y", frame_.view.y}, {"width", frame_.view.width}, {"height", frame_.view.height}};
  j["link_top_colour"] = {{"serial", rgb(Shaded(link_colour_[kSerial], {0, 0, 1}))},
                          {"fivebar", rgb(Shaded(link_colour_[kFiveBar], {0, 0, 1}))}};
  j["link_index_colours"] = view_.link_index_colours;
  {
    // Every text rectangle of the view as placed this frame (banners, legends, labels), for overlap tests.
    json labels = json::array();
    for (const LabelLayout::Placed& p : layout_.placed())
      labels.push_back({{"kind", p.kind}, {"text", p.text}, {"rect", p.rect}});
    j["view_text"] = labels;
    j["view_text_crowded"] = layout_.crowded();
    json banners = json::array();
    for (const Banner& b : banners_) banners.push_back({{"text", b.text}, {"rect", b.rect}});
    j["banners"] = banners;
  }
  j["cursor"] = {{"visible", cursor_.visible},
                 {"mechanism", IsMechanismTab(cursor_.mechanism)
                                   ? mech::ToString(mech::kMechanismKinds[static_cast<std::size_t>(cursor_.mechanism)])
                                   : ""},
                 {"caught", cursor_.caught},
                 {"hides_system_pointer", cursor_.hides_system_pointer},
                 {"px", {cursor_.px.x(), cursor_.px.y()}},
                 {"radius_px", cursor_.radius_px},
                 {"base_radius_px", kCursorRadiusPx},
                 {"definer", cursor_.definer},
                 {"rgb", rgb(cursor_.colour)}};
  json traj = json::object();
  for (const auto& sp : session_.sides()) {
    json pts = json::array();
    const std::size_t n = sp->trajectory.size();
    const std::size_t step = std::max<std::size_t>(1, n / 60);
    // Samples at the middle of a segment, in the colour the ribbon gives that segment (its end point's).
    for (std::size_t i = 0; view_.trajectory && i + 1 < n; i += step) {
      const TrajectoryPoint& a = sp->trajectory[i];
      const TrajectoryPoint& b = sp->trajectory[i + 1];
      const auto px = frame_.camera.Project(frame_.view, At(ToWorld(sp->index, (a.p_W + b.p_W) / 2), kTrajectoryZ));
      if (!px) continue;
      pts.push_back({{"px", {px->x(), px->y()}}, {"definer", b.definer}, {"rgb", rgb(DefinerColour(b.definer))}});
    }
    traj[std::string(mech::ToString(sp->kind()))] = pts;
  }
  j["trajectory"] = traj;
  json mechs = json::object();
  for (const auto& sp : session_.sides()) {
    const auto e = frame_.camera.Project(frame_.view, At(ToWorld(sp->index, sp->snap.step.p_WE), 0));
    const auto b = frame_.camera.Project(frame_.view, At(sp->offset, 0));
    mechs[std::string(mech::ToString(sp->kind()))] = {
        {"p_WE", {sp->snap.step.p_WE.x(), sp->snap.step.p_WE.y()}},
        {"e_px", e ? json::array({e->x(), e->y()}) : json()},
        {"base_px", b ? json::array({b->x(), b->y()}) : json()},
        {"definer", sp->snap.step.definer},
        {"lengths", LengthsJson(sp->params.linkage)},
        {"has_limits", mech::Limits(sp->params.linkage)[0].enabled || mech::Limits(sp->params.linkage)[1].enabled},
        {"mode_selected", ModeJson(sp->kind(), sp->mode)},
        {"mode_live", ModeJson(sp->kind(), sp->snap.step.mode)},
        {"mode_refusal", sp->mode_refusal},
        {"map_recomputes", sp->maps.recomputes()},
        {"servo_rate_hz", session_.ServoRates()[static_cast<std::size_t>(sp->index)]},
        {"servo_ticks", sp->snap.stats.ticks},
        {"servo_overruns", sp->snap.stats.overruns},
        {"servo_realtime_factor", sp->snap.stats.realtime_factor},
        {"servo_behind", sp->snap.stats.behind},
        {"servo_ticks_cut", sp->snap.stats.substeps_cut},
        {"tick_trace_dropped", sp->snap.stats.trace_dropped},
        {"pointer_late_knots", sp->mouse->late_knots()},
        {"pointer_dropped_knots", sp->mouse->dropped_knots()},
        {"behaviour", std::string(engine::ToString(sp->params.behaviour))},
        {"device", std::string(haptics::ToString(sp->snap.device))},
        {"engage", std::string(haptics::ToString(sp->snap.engage))},
        {"force_limit", sp->snap.force_limit},
        {"compare", CompareStatus(*sp)}};
  }
  j["mechanisms"] = mechs;
  j["errors"] = VisibleErrors();
  // A script's own error (a bad line's step) is not drawn: apart, so that "errors" is what the screen says.
  j["script_error"] = script_.error();
  {
    json legend = json::object(), rects = json::object();
    for (const auto& sp : session_.sides()) {
      json names = json::array(), entries = json::array();
      for (const figures::LegendEntry* e : LegendShown(sp->index)) {
        // The map layers by name ("view" entries are what the view draws besides the maps: listed in entries).
        if (e->layer != "view" && (names.empty() || names.back() != e->layer)) names.push_back(std::string(e->layer));
        entries.push_back(std::string(e->key));
      }
      const std::string key(mech::ToString(sp->kind()));
      legend[key] = view_.legend ? names : json::array();
      rects[key] = {{"rect", legend_rect_[static_cast<std::size_t>(sp->index)]},
                    {"entries", view_.legend ? entries : json::array()}};
    }
    j["legend"] = legend;
    j["legend_boxes"] = rects;
    j["layers"] = {{"reachable", view_.layers.reachable}, {"index", view_.layers.index},
                   {"singular", view_.layers.singular},   {"aspects", view_.layers.aspects},
                   {"limits", view_.layers.limits},       {"ghosts", view_.layers.ghosts}};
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
  auto pct = [&](double p) {
    return t.empty() ? 0.0
                     : 1e3 * t[std::min(t.size() - 1, static_cast<std::size_t>(p * static_cast<double>(t.size())))];
  };
  j["frame_build_ms"] = {{"p50", pct(0.5)}, {"p95", pct(0.95)}, {"p99", pct(0.99)}, {"max", pct(1.0)}};
  return j.dump(2);
}

}  // namespace kinhaptics::gui
