#pragma once
// The application state and the frame builder. The App is a thin client: each mechanism's state lives in
// its own haptics::ServoLoop (1 kHz thread); the App reads snapshots and sends commands. It owns only what
// the display needs: the camera, the map images, the trajectories, the panels' edits and the session's
// trials. No OpenGL and no GLFW here: BuildFrame runs between ImGui::NewFrame and ImGui::Render, and the
// renderer draws frame() afterwards (the benchmark drives it without a window).

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>
#include <array>
#include <chrono>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "frame.h"
#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/haptics/mouse_device.h"
#include "kinhaptics/haptics/openhaptics_device.h"
#include "kinhaptics/haptics/servo_loop.h"
#include "kinhaptics/scenes/cli.h"
#include "kinhaptics/scenes/scene.h"
#include "map_layers.h"
#include "script.h"

struct ImDrawList;

namespace kinhaptics::gui {

inline constexpr int kSerial = 0;
inline constexpr int kFiveBar = 1;

/// Where the cursor is drawn and how (the screenshot checker reads this from the status file).
struct CursorView {
  bool visible = false;
  int mechanism = -1;
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();   ///< in the mechanism's base frame [m]
  Eigen::Vector2d px = Eigen::Vector2d::Zero();    ///< on the framebuffer [px]
  double radius_px = 0;
  double definer = 1;
  Rgba colour;
  bool caught = false;                             ///< dragging (else hovering)
  /// The system pointer is hidden over the view: the drawn cursor replaces it (it lags the mouse where the
  /// friction holds the proxy, which a visible pointer would give away). Not for a stylus-driven cursor.
  bool hides_system_pointer = false;
};

/// One point of a trajectory: E in the mechanism's W and the active definer there.
struct TrajectoryPoint {
  Eigen::Vector2d p_W;
  double definer;
};

/// A finished (or abandoned) trial of the evaluation (paper section 4.4).
struct Trial {
  std::string case_name;
  int mechanism = kSerial;
  haptics::DeviceKind device = haptics::DeviceKind::kMouse;
  bool force_feedback = true;
  engine::Behaviour behaviour = engine::Behaviour::kKinematic;
  bool reached = false;
  double time_s = 0;
  double index_min = 1, index_max = 0;
  double path_length_m = 0;
  double force_max_n = 0;
};

struct AppOptions {
  std::string scene_path;        ///< empty: the built-in default scene
  std::string results_path = "kinhaptics_results.csv";  ///< editable in the Evaluation panel
  std::string participant = "gui";                       ///< label of the recorded trials, editable there
  bool start_servo_threads = true;  ///< false: the caller ticks the loops (never used by the app itself)
  bool probe_stylus = true;         ///< try to open the OpenHaptics stylus at start
  bool use_mouse = true;            ///< false: ignore the system pointer (screenshots: only the script moves)
};

class App {
 public:
  explicit App(const AppOptions& options);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  /// Builds one frame at wall time now_s [s]: input, script, snapshots, maps, geometry, panels.
  /// Call between ImGui::NewFrame() and ImGui::Render(); ImGui's DisplaySize is the framebuffer size.
  void BuildFrame(double now_s);
  const FrameGeometry& frame() const { return frame_; }

  /// Replays a script from the next frame on.
  void SetScript(std::vector<ScriptStep> steps);
  /// True when no script is loaded or it has run to its end.
  bool ScriptDone() const { return script_pos_ >= script_.size(); }

  /// Loads a scene file; on error keeps the current scene and shows the loader's one line. True when loaded.
  bool LoadSceneFile(const std::string& path);
  /// Changes a parameter by name, as the sliders do ("serial.l1", "fivebar.l3", "serial.limit1_deg"...).
  /// Returns the error text (the state unchanged) when the name or value is invalid.
  std::optional<std::string> SetParameter(const std::string& field, const std::string& value);

  /// Where the evaluation appends its trials from now on. On a bad path (scenes::CheckResultsFile) keeps the
  /// current one and returns (and shows) the reason.
  std::optional<std::string> SetResultsPath(const std::string& path);
  const std::string& results_path() const { return options_.results_path; }
  /// Closes and reopens the stylus after it failed (or was not found at start) and gives it back to the
  /// mechanism it drove. Returns why not when it cannot (still absent, or working).
  std::optional<std::string> ReconnectStylus();
  /// Gives the stylus to the other mechanism (kSerial or kFiveBar): its loop gets the springs' cap and the
  /// mapping first, then the device, once the first loop has let go of it.
  void MoveStylusTo(int side);

  /// The status written next to a screenshot (JSON text): cursor, view, link colours, trajectory samples,
  /// visible errors, frame-build and servo-rate figures.
  std::string StatusJson() const;
  /// Errors currently on screen (scene loader, invalid inputs, loop notices).
  std::vector<std::string> VisibleErrors() const;
  /// Frame-build durations [s] of the frames so far (most recent last, at most 100000).
  const std::vector<double>& frame_build_times() const { return frame_build_times_; }
  /// The servo loops' measured rates [Hz] (0 before the first second).
  std::array<double, 2> ServoRates() const;

 private:
  struct Side;
  struct Evaluation;

  // Scene and loops.
  void ApplyScene(const scenes::Scene& scene);
  void StartLoops();
  void SendParams(int m);
  // The parameters a side's loop runs with: the panels' ones, with the springs the stylus feels (coupler K,
  // and B with it, and the friction proxy's spring) capped at haptics::MaxSceneStiffness on the side the
  // stylus drives, so that a scaled-up workspace cannot make the device unstable.
  engine::SimulationParams LoopParams(const Side& s) const;
  // The stylus mapping of a side: the device's workspace over the side's map box (haptics::FitStylusMapping).
  haptics::WorkspaceMapping StylusMapping(const Side& s) const;
  void SendMode(int m, const engine::Mode& mode);
  void SelectCase(int index);
  // Per frame.
  void ReadSnapshots();
  void StepScript(double now_s);
  void HandleMouse();
  void HandleKeys();
  void UpdatePointerDevice();
  void UpdateEvaluation();
  void UpdateTrajectories();
  void UpdateMaps(double now_s);
  void FlushCommands(double now_s);
  void BuildGeometry();
  void BuildCursor();
  void DrawOverlays();
  // Panels (panels.cpp).
  void DrawPanels();
  void PanelParameters(int m);
  void PanelKinematics(int m);
  void PanelDefiners(int m);
  void PanelFriction(int m);
  void PanelModes(int m);
  void PanelBehaviour(int m);
  void PanelDevice();
  void PanelCases();
  void PanelEvaluation();
  void PanelView();
  void PanelRates();
  // The compare ghost (compare_view.cpp): the other behaviour from the same proxy.
  enum class CompareTrialStep { kStart, kUpdate, kEnd };
  std::optional<std::string> SetCompare(int m, const std::string& value);  ///< "on" | "off"
  double CompareDistance(const Side& s) const;  ///< |E - ghost E| [m]
  void PanelCompare(int m);
  void DrawCompareGhost(const Side& s);
  void DrawCompareLabel(const Side& s, ImDrawList* dl);
  void UpdateCompareTrial(const Side& s, CompareTrialStep step);
  nlohmann::json CompareStatus(const Side& s) const;
  // Helpers.
  double HoverDefiner(int m, const Eigen::Vector2d& p_W) const;
  Eigen::Vector2d ToWorld(int m, const Eigen::Vector2d& p_W) const;
  int SideAt(const Eigen::Vector2d& p_world) const;
  void ResetView();
  void Key(char k);
  void RecordTrial(const Trial& t);

  AppOptions options_;
  scenes::Scene scene_;
  std::string scene_error_;   ///< the loader's one line of the last failed load (shown until the next load)
  std::string results_error_;
  bool mouse_in_view_ = false;  ///< the system pointer is over the 3-D view and no panel wants it
  std::string device_error_;  ///< the last device failure a loop reported (it fell back to the mouse)
  // The Evaluation panel's edit buffers for options_.results_path and options_.participant.
  std::array<char, 512> results_path_edit_{};
  std::array<char, 128> participant_edit_{};
  std::unique_ptr<Side> sides_[2];
  std::unique_ptr<Evaluation> eval_;
  std::unique_ptr<haptics::OpenHapticsDevice> stylus_;
  bool stylus_found_ = false;
  std::string stylus_status_;
  int stylus_side_ = kSerial;   ///< the mechanism the stylus drives
  bool force_feedback_ = true;
  int current_case_ = -1;

  // View.
  FrameGeometry frame_;
  Camera default_camera_;
  MapLayerToggles layers_;
  bool show_trajectory_ = true;
  bool show_panels_ = true;
  bool open_all_panels_ = false;  ///< open every collapsing header on the next frame (script `panels open`)
  int shown_tab_ = -1;            ///< select this mechanism's tab on the next frame (script `panels MECH`)
  double panel_width_ = 430;

  // Pointer: from the mouse, or from the script while one runs.
  struct Pointer {
    bool valid = false;
    int mechanism = -1;
    Eigen::Vector2d p_W = Eigen::Vector2d::Zero();
    bool pressed = false;
  } pointer_;
  int caught_ = -1;                                        ///< mechanism being dragged, -1 none
  Eigen::Vector2d grab_offset_W_ = Eigen::Vector2d::Zero();  ///< E - pointer at the catch [m]
  CursorView cursor_;
  bool rotating_ = false, zooming_ = false;
  Eigen::Vector2d last_mouse_px_ = Eigen::Vector2d::Zero();

  // Script.
  std::vector<ScriptStep> script_;
  std::size_t script_pos_ = 0;
  double step_start_s_ = -1;
  int step_start_frame_ = 0;
  Eigen::Vector2d move_from_W_ = Eigen::Vector2d::Zero();
  std::string script_error_;

  // Timing.
  int frame_index_ = 0;
  double last_now_s_ = 0;
  std::vector<double> frame_build_times_;
  double graphics_rate_hz_ = 0;
};

}  // namespace kinhaptics::gui
