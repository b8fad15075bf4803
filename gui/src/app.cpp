// The frame builder: snapshots in, commands out; the maps, geometry and overlays of the view (the input
// and the script are in app_input.cpp).
#include "app.h"

#include <imgui.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "app_state.h"
#include "draw.h"
#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/mechanisms/fast_kinematics.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/scenes/runner.h"
#include "mode_check.h"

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
      if (dx != 0 || dy != 0)
        dl->AddText(ImVec2(at.x + static_cast<float>(dx), at.y + static_cast<float>(dy)), IM_COL32(8, 8, 10, 255),
                    text);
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
    const int mode =
        view_.layers.shown_mode >= 0 ? std::min(view_.layers.shown_mode, mech::ModeCount(s.kind()) - 1) : s.ModeIndex();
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
    const int mode =
        view_.layers.shown_mode >= 0 ? std::min(view_.layers.shown_mode, mech::ModeCount(s.kind()) - 1) : s.ModeIndex();
    s.maps.AddCurves(frame_.overlay, view_.layers, mode, s.offset, std::max(0.0012, 2.0 * mpp), kCurveZ);
    const engine::StepOutput& st = s.snap.step;
    // The links in their mechanism's colour, or (the paper's manipulator colour changing) in the definer's.
    const Rgba link = view_.link_index_colours ? DefinerColour(st.definer) : kLinkColours[s.index];
    link_colour_[static_cast<std::size_t>(s.index)] = link;
    // The linkage in force in the loop (q belongs to it).
    const mech::Linkage& linkage = s.snap.params.linkage;
    DrawLinkage(frame_.opaque, linkage, Configuration(st), s.offset, link);
    if (mech::IsSerial(s.params.linkage)) {
      if (view_.other_posture) {
        // The other posture at the same E (the inverse kinematics' second solution), as an outline.
        engine::Mode other = st.mode;
        other.posture = -st.mode.posture;
        if (const auto q = mech::SolveInverse(linkage, st.p_WE, other)) {
          constexpr Rgba kPostureGhost{1.0f, 0.75f, 0.35f, 0.75f};
          const double gz = kLinkZ + 2 * kLinkHeight + 0.004;
          const Eigen::Vector2d elbow = s.offset + mech::JointPoints(linkage, *q).elbow[0];
          frame_.transparent.AddSegment(s.offset, elbow, 0.008, gz, kPostureGhost);
          frame_.transparent.AddSegment(elbow, s.offset + st.p_WE, 0.008, gz, kPostureGhost);
          frame_.transparent.AddDisc(elbow, 0.01, gz, kPostureGhost);
        }
      }
    } else if (view_.layers.ghosts) {
      // The other assembly mode at the same actuated angles, and the other working modes at the same E.
      const mech::FiveBar& fb = *mech::AsFiveBar(linkage);
      const mech::FiveBarConfig c{st.q.x(), st.q.y(), st.theta3, st.theta4};
      auto ghost = [&](const mech::FiveBarConfig& g, double width, const char* legend, float alpha) {
        DrawLinkageGhost(frame_.transparent, linkage, {g.theta1, g.theta2, g.theta3, g.theta4}, s.offset, width, kLinkZ,
                         FromLegend(figures::FindLegendEntry(legend)->colour, alpha), 2 * width);
      };
      for (const auto& d : mech::SolveDirectBoth(fb, st.q)) {
        if (d && mech::AssemblyMode(*d) != mech::AssemblyMode(c)) ghost(*d, 0.003, "assembly_ghost", 0.55f);
      }
      const auto inverse = mech::SolveInverseAll(fb, st.p_WE);
      for (std::size_t i = 0; i < inverse.size(); ++i) {
        if (inverse[i] && static_cast<int>(i) != mech::WorkingModeIndex(mech::GetWorkingMode(c))) {
          ghost(*inverse[i], 0.0025, "working_ghost", 0.35f);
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
        frame_.overlay.AddDisc(ToWorld(m, o.p_WC), o.radius + 0.5 * w, kMarkerZ, {1.0f, 0.6f, 0.0f, 1.f},
                               o.radius - 0.5 * w, 96);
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
                  mech::ShortName(sp->kind()).data(), sp->snap.stats.realtime_factor, sp->snap.params.dt);
    banner(text);
  }
  // A force error pauses the forces (the stylus stays): said while it lasts, gone when they resume.
  for (const auto& sp : session_.sides()) {
    if (sp->snap.notice != haptics::Notice::kForcesPaused) continue;
    std::string text = std::string(mech::ShortName(sp->kind())) + ": ";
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
      const Eigen::Vector2d d =
          (*pt - *po).norm() > 1 ? Eigen::Vector2d((*pt - *po).normalized()) : Eigen::Vector2d(1, 0);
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
  for (const auto& sp : session_.sides()) {
    const PlaneImage& img = frame_.maps[static_cast<std::size_t>(sp->index)];
    const auto px = frame_.camera.Project(vp, At({(img.lo.x() + img.hi.x()) / 2, img.lo.y()}, 0));
    if (!px) continue;
    const std::string label =
        std::string(mech::DisplayName(sp->kind())) + "  -  " + mech::ModeText(sp->kind(), sp->snap.step.mode);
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
        const Eigen::Vector2d a =
            layout_.Place("case_point", text, *p, size.x, size.y, LabelLayout::Around(size.x, size.y, 8), 1.0);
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
