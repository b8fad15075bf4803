#pragma once
// Private to gui/src: the App's evaluation, shared by the App's sources (app.cpp, its panels, views and
// status JSON; the per-mechanism state is the session's Side: session.h).

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app.h"
#include "draw.h"

namespace kinhaptics::gui {

namespace mech = kinhaptics::mechanisms;

// The view's constants (app.cpp draws with them, status_json.cpp reports them).
// Heights of the flat marks above the plane [m], in drawing order (the map image lies at z = 0).
constexpr double kGridZ = -0.002;
constexpr double kCurveZ = 0.0008;
constexpr double kMarkerZ = 0.0011;  // origin and target rings, under the trajectory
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
// The live pointer's knots lead the device clock by 1.25 x the longest of the last frames' intervals,
// within these bounds [s] (mouse_device.h).
constexpr double kLiveDelayMin = 0.02;
constexpr double kLiveDelayMax = 0.25;
// A script's pointer steps are played this far ahead of its clock, and a step run at the clock times what
// follows from the clock this much on [s] (script_player.h): at 8 Hz of graphics a frame is 0.125 s.
constexpr double kScriptLookahead = 0.5;
constexpr double kScriptMargin = 0.02;
// Frame-build samples kept for the status file and the rates panel.
constexpr std::size_t kFrameTimesMax = 100000;
// Background of a refused mode change's text under the mechanism (the screenshot checker looks for it).
constexpr Rgba kRefusalBackground{0.70f, 0.33f, 0.04f, 0.94f};
// The case's marks: origin yellow, target pink (rings on the plane and their labels).
constexpr Rgba kOriginLabelColour{1.0f, 0.9f, 0.1f, 1.f};
constexpr Rgba kTargetLabelColour{1.0f, 0.45f, 0.75f, 1.f};

struct App::Evaluation {
  bool running = false;
  Trial current;                       // what and how; its metrics copied from recorder after each frame
  evaluation::TrialRecorder recorder;  // the current trial's metrics, from the catch
  std::vector<Trial> trials;
  int last_caught = -1;
  std::string abandoned;    // why the last trial ended early, shown in the panel
  int abandoned_count = 0;  // trials ended early by a case change or a scene load
  // The compare ghost's trial, run alongside the current one (compare_view.cpp).
  bool ghost_running = false;
  Trial ghost;
  evaluation::TrialRecorder ghost_recorder;  // the ghost's motion (its E, its definer, the force it would send)
  double ghost_reached_s = -1;               // the ghost's time to the target, or -1 [s]
};

}  // namespace kinhaptics::gui
