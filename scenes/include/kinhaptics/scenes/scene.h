#pragma once
/// A scene: the two linkages (serial RR arm, five-bar) with their simulation parameters and initial modes,
/// the scripted hand's defaults, and the study cases (paper section 4.3). Read from TOML (toml++); the
/// format, every default and its unit are documented in scenes/README.md and scenes/default.toml.
/// LoadScene never throws and never touches a Scene the caller already has: on error it returns a
/// ParseError whose ToString() is the one line "FILE:LINE:COL: field: what was wrong (got VALUE)".

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "kinhaptics/engine/simulation.h"

namespace kinhaptics::scenes {

/// Longest simulated run accepted [s] (a scene's timeout, --timeout): 1e6 s is 1e9 ticks at 1 kHz.
inline constexpr double kMaxRunTimeout = 1e6;
/// Range of the scripted hand's speed [m/s]: from 0.1 mm/s (a 0.3 m path takes under an hour of simulated
/// time, seconds of wall time) to 10 m/s (far beyond a hand). Slower speeds made runs last hours of wall time.
inline constexpr double kMinHandSpeed = 1e-4;
inline constexpr double kMaxHandSpeed = 10.0;
/// Longest walk of the scripted hand along a case's path (path length / speed) [s]: an hour of simulated
/// time, a few seconds of wall time in the kinematic behaviour.
inline constexpr double kMaxHandWalkTime = 3600.0;
/// Most servo ticks one headless run may take (time-out / simulation.dt): the longest walk at 1 kHz and its
/// time-out of twice that with room to spare (10 000 s). The walk and the time-out are seconds; what bounds
/// the work is seconds / dt, so a finer dt shortens the longest walk and time-out accepted (dt = 1e-5 s:
/// 100 s), and both are refused with this bound.
inline constexpr double kMaxRunTicks = 1e7;

/// A circular obstacle the trajectory must avoid, in W.
struct Obstacle {
  Eigen::Vector2d p_WC = Eigen::Vector2d::Zero();  ///< centre [m]
  double radius = 0.01;                            ///< radius [m], > 0
};

/// "Change the posture / working mode" instruction of a study case (case 3): when the scripted hand has
/// reached waypoint `after_waypoint` (0: the origin, k: the k-th waypoint), the runner switches to `mode`.
struct ModeChange {
  int after_waypoint = 0;  ///< 0 = at the origin, 1..n = after the n-th waypoint
  engine::Mode mode;       ///< the mode to switch to (serial: posture; five-bar: working and assembly mode)
};

/// How the scripted hand holds the stylus in a case (haptics::ScriptedHandParams; the defaults are its).
struct HandHold {
  double stiffness = 200;  ///< hand stiffness K_h [N/m]
  double damping = 8;      ///< hand damping B_h [N*s/m]
  double max_lead = 0.02;  ///< the hand's target waits when this far ahead of the stylus [m]
  double mass = 0.1;       ///< stylus + hand mass m_h [kg]
};

/// One study case: move E of `mechanism` from origin to target (within catch_radius), optionally through
/// waypoints, avoiding obstacles, changing mode where told.
struct StudyCase {
  std::string name;  ///< unique per mechanism, e.g. "smooth"
  engine::MechanismKind mechanism = engine::MechanismKind::kSerial;
  Eigen::Vector2d p_WOrigin = Eigen::Vector2d::Zero();  ///< origin point [m]
  Eigen::Vector2d p_WTarget = Eigen::Vector2d::Zero();  ///< target point [m]
  double catch_radius = 0.01;                           ///< E within this of a point "catches" it [m]
  std::vector<Obstacle> obstacles;                      ///< circular obstacles (at most engine::kMaxObstacles)
  bool collide_links = false;                           ///< the links collide with the obstacles too, not only E
  std::vector<Eigen::Vector2d> waypoints;               ///< intermediate points of the scripted path [m]
  engine::Mode start_mode;                              ///< mode at the origin (default: the mechanism's)
  std::optional<ModeChange> mode_change;                ///< case 3: where and to what the mode changes
  std::string text;                                     ///< short text for the student
  double speed = 0.05;                                  ///< scripted hand speed along the path [m/s]
  /// Per segment of the path (origin -> waypoint 1 -> ... -> target) the hand's speed [m/s]; empty: `speed`
  /// on every segment, else one per segment.
  std::vector<double> segment_speeds;
  HandHold hand;          ///< how stiffly the scripted hand holds the stylus
  double timeout = 20.0;  ///< give up after this simulated time [s]
  int claim = 0;          ///< paper 4.3 case kind: 1 smooth, 2 close to a singularity / limit, 3 mode change; 0 none
};

/// One linkage of the scene: everything its Simulation needs and its initial mode.
struct MechanismSetup {
  engine::SimulationParams params;  ///< linkage (geometry, limits), masses, behaviour, coupler, friction, dt
  engine::Mode initial_mode;        ///< initial posture / working mode / assembly mode
  bool in_file = false;             ///< the file has this mechanism's section ([serial] / [fivebar])
};

/// A whole scene file.
struct Scene {
  std::string path;              ///< the file it was read from ("<default>" for the built-in default scene)
  std::string title;             ///< [scene] title
  std::string text;              ///< [scene] text, shown to the student
  MechanismSetup serial;         ///< [serial] (+ [simulation]); params.linkage holds a SerialArm
  MechanismSetup fivebar;        ///< [fivebar] (+ [simulation]); params.linkage holds a FiveBar
  std::vector<StudyCase> cases;  ///< [[case]] in file order

  /// The setup of one mechanism.
  const MechanismSetup& Setup(engine::MechanismKind k) const;
  /// The case with this name and mechanism, nullptr when absent.
  const StudyCase* FindCase(std::string_view name, engine::MechanismKind k) const;
  /// The case with this name for any mechanism (first in file order), nullptr when absent.
  const StudyCase* FindCase(std::string_view name) const;
};

/// Where and why a scene file is bad. line/column are 1-based (0 when the file could not be read).
struct ParseError {
  std::string file;
  int line = 0;
  int column = 0;
  std::string field;    ///< dotted key path, e.g. "case[2].target" or "fivebar.l3"
  std::string message;  ///< what was wrong, e.g. "must be > 0 [m]"
  std::string got;      ///< the offending value as written (may be empty)
  /// "FILE:LINE:COL: field: message (got VALUE)"; the "(got ...)" part only when got is non-empty.
  std::string ToString() const;
};

/// The loaded scene or the error (exactly one).
using SceneResult = std::variant<Scene, ParseError>;

/// Reads, parses and validates a scene file. Never throws.
SceneResult LoadScene(const std::string& path);
/// Parses and validates scene text; `name` is used as FILE in errors and as Scene::path.
SceneResult ParseScene(std::string_view text, const std::string& name);
/// The built-in default scene (the text of scenes/default.toml compiled in), parsed; never fails.
Scene DefaultScene();
/// The text of scenes/default.toml as compiled in.
std::string_view DefaultSceneText();
/// The keys allowed in a section: "" (top level), "scene", "simulation", "simulation.coupler",
/// "simulation.friction", "serial", "fivebar", "runner", "case", "case.hand", "case.obstacles",
/// "case.mode_change". The parameters' keys (and the sub-tables that hold them) come from the parameter
/// table's rows (params.h), in its order; the others (names, modes, cases) are listed once, in scene.cpp.
std::vector<std::string> SceneKeys(std::string_view section);
/// Directory that holds the scene files in the source tree (scenes/), for finding lessons.
std::string SceneDirectory();

}  // namespace kinhaptics::scenes
