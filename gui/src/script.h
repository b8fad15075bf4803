#pragma once
// Scripted input for screenshots and tests: a tiny line format (documented in gui/README.md), parsed into
// steps and replayed against wall time by the app. Points are in the named mechanism's base frame W [m].
//
//   hover MECH X Y            put the pointer at (X, Y) without pressing
//   catch MECH                press on MECH's end-effector (the pointer jumps onto it)
//   move MECH X Y SECONDS     drag (or hover, when nothing is caught) linearly to (X, Y) over SECONDS
//   release                   let go
//   wait SECONDS              do nothing for SECONDS
//   frames N                  do nothing for N frames
//   key K                     press a key: r reset view, t show/hide trajectory, c clear trajectory,
//                             l legend on/off, n joint and link names on/off, h help, z undo
//   case MECH NAME            select the study case NAME of MECH (E is put on its origin)
//   mode MECH M1 [M2 [ASM]]   serial: posture M1; five-bar: working mode (M1, M2), assembly mode ASM
//   load FILE                 load a scene file (a bad one shows its error and keeps the current scene)
//   layer NAME on|off         a map layer: reachable, index, singular, aspects, limits, ghosts
//   panels open|tour|serial|fivebar|device|evaluation|view|friction
//                             open every panel / show every tab scrolled through / show a tab /
//                             open the Friction panel of the tab shown, scrolled to it
//   rotate DX DY              rotate the view as a right-button drag of (DX, DY) pixels does
//   zoom STEPS                zoom as STEPS wheel notches do (positive: closer)
//   set KEY VALUE [MECH]      a parameter by its scene key (scenes/params.h), in the scene's unit, e.g.
//                             serial.l1 0.25, fivebar.theta1_limits -1.5,1.0 (radians; or off),
//                             serial.masses[1] 0.08, simulation.coupler.stiffness 1500 (both linkages,
//                             or the MECH given); evaluation.results FILE.csv, evaluation.participant
//                             LABEL, device.stylus serial|fivebar|reconnect, MECH.compare on|off.
//                             The names before the table (serial.K, serial.limit1_deg) are errors that
//                             name the key.
// MECH is `serial` or `fivebar`. Blank lines and lines starting with # are ignored.

#include <Eigen/Core>
#include <string>
#include <vector>

namespace kinhaptics::gui {

enum class ScriptVerb {
  kHover,
  kCatch,
  kMove,
  kRelease,
  kWait,
  kFrames,
  kKey,
  kCase,
  kMode,
  kLayer,
  kSet,
  kLoad,
  kPanels,
  kRotate,
  kZoom
};

struct ScriptStep {
  ScriptVerb verb = ScriptVerb::kWait;
  int mechanism = 0;                              ///< 0 serial, 1 five-bar (set: -1 both)
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();  ///< hover / move point in the mechanism's W [m]
  double seconds = 0;                             ///< move / wait duration [s], never negative
  double zoom_steps = 0;                          ///< zoom: wheel steps, + in, - out
  int frames = 0;                                 ///< frames N
  std::vector<int> ints;                          ///< mode signs
  std::string text;                               ///< key, case name, layer name, field
  std::string value;                              ///< layer on|off, set value
  int line = 0;                                   ///< 1-based line in the file
};

/// Parses script text; throws std::invalid_argument "FILE:LINE: what was wrong (got 'TEXT')" on a bad line.
std::vector<ScriptStep> ParseScript(const std::string& text, const std::string& name);
/// Reads and parses a script file; throws std::invalid_argument when unreadable or bad.
std::vector<ScriptStep> LoadScript(const std::string& path);

}  // namespace kinhaptics::gui
