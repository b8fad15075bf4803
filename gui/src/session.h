#pragma once
// The GUI's session: the scene, both servo loops, the stylus and its hand-over between the mechanisms, and
// the parameters and commands sent to the loops (model apart from view: MuJoCo's simulate/ keeps the physics
// apart from its UI the same way). No ImGui, no OpenGL: the App reads the session and draws it, and
// tests/gui/session_test.cpp runs one bare. Each mechanism's state lives in its haptics::ServoLoop (1 kHz
// thread); the session keeps the last snapshot of each and the commands not yet sent.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/mouse_device.h"
#include "kinhaptics/haptics/servo_loop.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/workspace_map.h"
#include "kinhaptics/scenes/scene.h"
#include "map_layers.h"

namespace kinhaptics::gui {

/// Per-mechanism arrays and tabs are indexed by mechanisms::Index(kind): these are its two values.
inline constexpr int kSerial = mechanisms::Index(mechanisms::MechanismKind::kSerial);
inline constexpr int kFiveBar = mechanisms::Index(mechanisms::MechanismKind::kFiveBar);

/// "Serial arm" | "Five-bar": the mechanism's short name as a tab's or a legend's title.
inline std::string TitleName(mechanisms::MechanismKind k) {
  std::string s(mechanisms::ShortName(k));
  s[0] = static_cast<char>(s[0] - 'a' + 'A');
  return s;
}

/// One point of a trajectory: E in the mechanism's W and the active definer there.
struct TrajectoryPoint {
  Eigen::Vector2d p_W;
  double definer;
};

/// The Haply's device parameters for a serial port (haply_gui.cpp).
haptics::HaplyParams HaplyParamsFor(const std::string& port);
/// The Haply's stall time-out [s]: $KINHAPTICS_HAPLY_STALL_TIMEOUT within [0.05, 5] s, else 0.2 s (for a
/// machine so loaded that threads wait longer than that for a core, e.g. the tests among parallel builds).
double HaplyStallTimeout();
/// The serial ports that look like a Haply board, as one line ("none found" when none).
std::string HaplyPortsText();

struct SessionOptions {
  std::string scene_path;           ///< empty: the built-in default scene
  bool start_servo_threads = true;  ///< false: the caller ticks the loops (Side::loop->Tick())
  bool probe_stylus = true;         ///< try to open the OpenHaptics stylus at start
  std::string haply_port;           ///< non-empty: the Haply 2DIY on this serial port is the stylus instead
};

class Session {
 public:
  struct Side;
  /// What the session tells its owner as it happens (each may be empty).
  struct Hooks {
    std::function<void(const char* why)> end_trial_early;  ///< before a scene load or a case change
    std::function<void(int m)> case_selected;              ///< a case of mechanism m (kSerial, kFiveBar) chosen
    std::function<void(int m)> device_failed;              ///< m's loop fell back to the mouse
    std::function<void(int m)> mode_sending;               ///< a mode change of m passed the check, about to go
  };

  /// Probes the stylus (or opens the Haply) and loads options.scene_path (on error: the default scene, and
  /// scene_error() says why). No loop runs before Start.
  explicit Session(const SessionOptions& options);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  /// Applies the scene loaded at construction: starts both loops, selects the first case.
  void Start(Hooks hooks);
  /// The frame's wall time [s]: the time of the parameter changes and sends that follow.
  void SetNow(double now_s) { now_s_ = now_s; }

  // Scene and loops.
  void ApplyScene(const scenes::Scene& scene);
  /// Loads a scene file; on error keeps the current scene and keeps the loader's one line. True when loaded.
  bool LoadSceneFile(const std::string& path);
  void SelectCase(int index);
  /// Marks m's parameters (Side::params) changed: sent with FlushCommands, at most every 0.2 s.
  void SendParams(int m);
  /// Sends a mode change when the mode check (mode_check.h) allows it from the live configuration; else keeps
  /// the live mode and says why and what would work (Side::mode_refusal). True when sent. Five-bar: an
  /// assembly mode of 0 takes the one the working mode has at E, a working mode of (0, 0) the working mode
  /// that has the assembly mode asked for there (mode_check.h: ResolveFiveBarMode), as the panel's radios do.
  bool SendMode(int m, const engine::Mode& mode);
  /// Puts E at p_W in mode (case origin, inverse-kinematics pick); the panel follows the loop's answer.
  void SendReset(int m, const Eigen::Vector2d& p_W, const engine::Mode& mode);
  /// Asks m's loop to run the compare ghost (the other behaviour from the same proxy) or to stop it; the
  /// snapshot's `compare` says when it runs (Side::compare is what was asked).
  void SetCompare(int m, bool on);
  /// Reads both loops' snapshots (notices, the answers to mode commands). Once a frame, first.
  void ReadSnapshots();
  /// Sends what is pending: parameters (rate-limited), the stylus once the other loop has let go of it.
  void FlushCommands(double now_s);

  // The stylus.
  /// Gives the stylus to the other mechanism (kSerial or kFiveBar): its loop gets the springs' cap and the
  /// mapping first, then the device, once the first loop has let go of it.
  void MoveStylusTo(int side);
  /// Closes and reopens the stylus after it failed (or was not found at start) and gives it back to the
  /// mechanism it drove. Returns why not when it cannot (still absent, or working).
  std::optional<std::string> ReconnectStylus();
  /// "found: NAME" or "not found (reason)"; for the Haply the reason names the port and what it said.
  std::string StylusStatus() const;
  /// The parameters a side's loop runs with: the panels' ones, with the springs the stylus feels (coupler
  /// K_c, and B_c with it) capped at haptics::MaxSceneStiffness on the side the stylus drives, so that a scaled-up
  /// workspace cannot make the device unstable, and the friction anchor's spring K_f, which holds the hand still,
  /// at haptics::MaxSceneHoldStiffness (one encoder count changes its force by 0.02 N at most).
  engine::SimulationParams LoopParams(const Side& s) const;
  /// The stylus mapping of a side: the device's workspace over the side's map box (haptics::FitStylusMapping).
  haptics::WorkspaceMapping StylusMapping(const Side& s) const;
  /// The servo loops' measured rates [Hz]: the loop's figure over its last whole second, and before its
  /// first second the ticks since the first frame over the wall time since.
  std::array<double, 2> ServoRates() const;

  // State (the App's panels read it; the commands above change it).
  const scenes::Scene& scene() const { return scene_; }
  const int& current_case() const { return current_case_; }
  Side& side(int m) { return *sides_[m]; }
  const Side& side(int m) const { return *sides_[m]; }
  std::unique_ptr<Side> (&sides())[2] { return sides_; }
  const std::unique_ptr<Side> (&sides() const)[2] { return sides_; }
  const std::unique_ptr<haptics::Device>& stylus() const { return stylus_; }
  const bool& stylus_found() const { return stylus_found_; }
  const int& stylus_side() const { return stylus_side_; }
  std::string& stylus_status() { return stylus_status_; }
  const std::string& stylus_status() const { return stylus_status_; }
  const std::string& haply_ports() const { return haply_ports_; }
  /// The loader's one line of the last failed load (kept until the next load).
  const std::string& scene_error() const { return scene_error_; }
  std::string& scene_error() { return scene_error_; }
  /// The last device failure a loop reported (it fell back to the mouse).
  const std::string& device_error() const { return device_error_; }
  /// Force feedback on both loops (the Device panel's check box sends SetForceFeedback).
  bool& force_feedback() { return force_feedback_; }
  bool force_feedback() const { return force_feedback_; }

 private:
  void StartLoops();
  // After a mode command: the panel's mode becomes the live one, with the reason when it was refused.
  void SettleMode(int m);

  SessionOptions options_;
  Hooks hooks_;
  double now_s_ = 0;
  scenes::Scene scene_;
  std::string scene_error_;
  std::string device_error_;
  std::unique_ptr<Side> sides_[2];
  std::unique_ptr<haptics::Device> stylus_;  ///< the force device: OpenHaptics, or the Haply (--haply)
  std::string haply_ports_;                  ///< serial ports that look like a Haply board, for the Device panel
  bool stylus_found_ = false;
  std::string stylus_status_;
  int stylus_side_ = kSerial;  ///< the mechanism the stylus drives
  bool force_feedback_ = true;
  int current_case_ = -1;
};

namespace mech = kinhaptics::mechanisms;

struct Session::Side {
  int index = kSerial;
  engine::SimulationParams params;           // the last good parameters, in force in the loop
  engine::Mode mode;                         // the mode the panel shows: the live one, or one just sent (mode_pending)
  bool mode_pending = false;                 // a mode or reset sent; the loop's answer is not in the snapshot yet
  std::uint64_t mode_sent_tick = 0;          // the snapshot's tick when it was sent
  std::optional<Eigen::Vector2d> reset_p_W;  // where a pending reset puts E [m]
  std::string mode_refusal;                  // why the last mode change was refused (shown until the next change)
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // W's origin in the world [m]
  std::unique_ptr<haptics::MouseDevice> mouse;
  std::unique_ptr<haptics::ServoLoop> loop;
  haptics::Snapshot snap;
  bool have_snap = false;
  std::vector<haptics::TickSample> ticks;  // the loop's ticks since the last frame, oldest first
  std::uint64_t rate_start_tick = 0;       // the servo rate before the loop's first whole second: ticks
  double rate_start_s = -1;                //   since the first frame's snapshot, over the wall time since
  MapLayers maps;
  std::vector<TrajectoryPoint> trajectory;
  std::uint32_t seen_notices = 0;
  std::string notice;  // the loop's latest notice text, shown in the panels
  // Panel edits (GUI-edge values; degrees carry _deg).
  std::string input_error;  // the last invalid input, shown where it was typed
  std::string input_error_field;
  std::array<float, 2> dk_deg{0, 0};
  bool dk_follow = true;  // the sliders follow the live configuration until touched
  std::array<float, 2> ik_point{0.2f, 0.1f};
  int ik_pick = -1;
  haptics::DeviceKind want_device = haptics::DeviceKind::kMouse;
  bool device_pending = false;     // want_device not yet sent (waiting for the other loop to let go)
  bool params_pending = false;     // params changed in the GUI, not yet sent to the loop
  double params_sent_s = -1e9;     // wall time of the last kSetParams [s]
  double params_changed_s = -1e9;  // wall time of the last change [s]
  bool compare = false;            // the compare ghost asked for (snap.compare: it runs)

  /// Which mechanism: the linkage's kind (its index is index).
  mech::MechanismKind kind() const { return mech::Kind(params.linkage); }
  int ModeIndex() const { return mech::ModeIndex(kind(), mode); }
};

}  // namespace kinhaptics::gui
