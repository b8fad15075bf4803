#pragma once
// The application state and the frame builder. The App is a thin client: each mechanism's state lives in
// its own haptics::ServoLoop (1 kHz thread); the App reads snapshots and sends commands. It owns only what
// the display needs: the camera, the map images, the trajectories, the panels' edits and the session's
// trials. No OpenGL and no GLFW here: BuildFrame runs between ImGui::NewFrame and ImGui::Render, and the
// renderer draws frame() afterwards (the benchmark drives it without a window).

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <deque>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "frame.h"
#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/evaluation/trial_recorder.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/mouse_device.h"
#include "kinhaptics/haptics/openhaptics_device.h"
#include "kinhaptics/haptics/servo_loop.h"
#include "kinhaptics/scenes/params.h"
#include "kinhaptics/scenes/scene.h"
#include "label_layout.h"
#include "map_layers.h"
#include "panels.h"
#include "script.h"
#include "script_player.h"
#include "session.h"

struct ImDrawList;

namespace kinhaptics::gui {

/// The panel's tabs: one per mechanism (kSerial, kFiveBar), then these.
inline constexpr int kTabDevice = 2;
inline constexpr int kTabEvaluation = 3;
inline constexpr int kTabView = 4;
inline constexpr int kTabCount = 5;
/// A mechanism's tab (its index is the mechanism's, mechanisms::Index).
inline constexpr bool IsMechanismTab(int tab) { return tab >= 0 && tab < kTabDevice; }

/// Where the cursor is drawn and how (the screenshot checker reads this from the status file).
struct CursorView {
  bool visible = false;
  int mechanism = -1;
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();  ///< in the mechanism's base frame [m]
  Eigen::Vector2d px = Eigen::Vector2d::Zero();   ///< on the framebuffer [px]
  double radius_px = 0;
  double definer = 1;
  Rgba colour;
  bool caught = false;  ///< dragging (else hovering)
  /// The system pointer is hidden over the view: the drawn cursor replaces it (it lags the mouse where the
  /// friction holds the proxy, which a visible pointer would give away). Not for a stylus-driven cursor.
  bool hides_system_pointer = false;
};

struct AppOptions {
  std::string scene_path;                               ///< empty: the built-in default scene
  std::string results_path = "kinhaptics_results.csv";  ///< editable in the Evaluation panel
  std::string participant = "gui";                      ///< label of the recorded trials, editable there
  bool start_servo_threads = true;  ///< false: the caller ticks the loops (never used by the app itself)
  bool probe_stylus = true;         ///< try to open the OpenHaptics stylus at start
  std::string haply_port;           ///< non-empty: the Haply 2DIY on this serial port is the stylus instead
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
  bool ScriptDone() const { return script_.Done(); }

  /// Loads a scene file; on error keeps the current scene and shows the loader's one line. True when loaded.
  bool LoadSceneFile(const std::string& path) { return session_.LoadSceneFile(path); }
  /// Changes a parameter by its scene key (scenes/params.h: "serial.l1", "serial.theta1_limits",
  /// "simulation.coupler.stiffness"), with the value as text in the key's unit, as the script's `set` does.
  /// linkage (kSerial, kFiveBar) picks the linkage of a simulation.* key; -1: both. The names before the table
  /// ("serial.K", "serial.limit1_deg") are refused with the key to use (scenes::RenamedKeyError).
  /// Returns the error text (the state unchanged) when the name or value is invalid.
  std::optional<std::string> SetParameter(const std::string& field, const std::string& value, int linkage = -1);
  /// The parameters a linkage's panels show (kSerial, kFiveBar).
  const engine::SimulationParams& params(int linkage) const;

  /// Where the evaluation appends its trials from now on. On a bad path (evaluation::CheckResultsFile) keeps the
  /// current one and returns (and shows) the reason.
  std::optional<std::string> SetResultsPath(const std::string& path);
  const std::string& results_path() const { return options_.results_path; }
  /// Closes and reopens the stylus after it failed (or was not found at start) and gives it back to the
  /// mechanism it drove. Returns why not when it cannot (still absent, or working).
  std::optional<std::string> ReconnectStylus() { return session_.ReconnectStylus(); }
  /// "found: NAME" or "not found (reason)"; for the Haply the reason names the port and what it said.
  std::string StylusStatus() const { return session_.StylusStatus(); }
  /// Gives the stylus to the other mechanism (kSerial or kFiveBar): its loop gets the springs' cap and the
  /// mapping first, then the device, once the first loop has let go of it.
  void MoveStylusTo(int side) { session_.MoveStylusTo(side); }

  /// The status written next to a screenshot (JSON text): cursor, view, link colours, trajectory samples,
  /// visible errors, frame-build and servo-rate figures.
  std::string StatusJson() const;
  /// Errors currently on screen (scene loader, invalid inputs, loop notices).
  std::vector<std::string> VisibleErrors() const;
  /// Frame-build durations [s] of the frames so far (most recent last, at most 100000).
  const std::vector<double>& frame_build_times() const { return frame_build_times_; }
  /// The servo loops' measured rates [Hz] (0 before the first second).
  std::array<double, 2> ServoRates() const { return session_.ServoRates(); }
  /// The scene, the loops and the stylus this App shows.
  Session& session() { return session_; }

 private:
  using Side = Session::Side;
  struct Evaluation;

  // The frame's pieces, in BuildFrame's order.
  void NewFrame(double now_s);  ///< timing, the view's rectangle, the start view for the display's size
  void Input(double now_s);     ///< the script clock, snapshots and ticks in, the trial timed; the script, or the mouse
                                ///< and the keys; the pointer's device
  void Update(double now_s);    ///< trajectories, the maps
  void BuildView();             ///< the 3-D geometry for the renderer, the cursor, the view's overlays
  void EndFrame(double now_s, std::chrono::steady_clock::time_point build_start);  ///< commands out, build time
  // The script player's target: the App's pointer, view, panels and parameters (app.cpp).
  struct ScriptHost;
  void HandleMouse();
  void HandleKeys();
  void UpdatePointerDevice();
  void UpdateEvaluation();
  void EvaluateTick(const scenes::StudyCase& c, const Side& s, const haptics::TickSample& t);
  haptics::Snapshot tick_snap_;  ///< the evaluation's scratch: a tick's figures in a snapshot
  std::uint64_t last_evaluated_tick_ = ~std::uint64_t{0};
  void UpdateTrajectories();
  void UpdateMaps(double now_s);
  void BuildGeometry();
  void BuildCursor();
  void DrawOverlays();
  void DrawBanners();
  std::string RunningText(const Side& s) const;
  LabelLayout layout_;  ///< this frame's text rectangles (banners, legends, labels)
  struct Banner {
    std::string text;
    PxRect rect;
  };
  std::vector<Banner> banners_;        ///< the error banners as drawn this frame
  std::array<Rgba, 2> link_colour_{};  ///< each mechanism's link colour as drawn this frame
  // The legend of each mechanism in the view (legend_overlay.cpp): only the layers shown, from
  // figures/legend.h, with the active definer's name and its 0..1 scale.
  std::vector<const figures::LegendEntry*> LegendShown(int m) const;
  void DrawLegends();
  // The panel window (panels.cpp): the tab bar, the tour, and the panels of panels.h over the session.
  struct PanelHost;
  void DrawPanels();
  // The compare ghost (compare_view.cpp): the other behaviour from the same proxy (its panel: panels.h).
  enum class CompareTrialStep { kStart, kUpdate, kEnd };
  void DrawCompareGhost(const Side& s);
  void DrawCompareLabel(const Side& s, ImDrawList* dl);
  void UpdateCompareTrial(const haptics::TickSample& tick, CompareTrialStep step);
  nlohmann::json CompareStatus(const Side& s) const;
  // Helpers.
  double HoverDefiner(int m, const Eigen::Vector2d& p_W) const;
  Eigen::Vector2d ToWorld(int m, const Eigen::Vector2d& p_W) const;
  int SideAt(const Eigen::Vector2d& p_world) const;
  void ResetView();
  void Key(char k);
  // Undo (Ctrl+Z, script `key z`): the parameters or the mode of a mechanism as they were before the last
  // change made in the panels or by a script (a slider's drag is one change).
  struct UndoEntry {
    int mechanism = kSerial;
    bool is_mode = false;
    std::string field;  ///< the parameter's key, or "mode"
    engine::SimulationParams params;
    engine::Mode mode;
    double time_s = 0;
  };
  void PushUndo(int m, bool is_mode, const std::string& field);
  // Parameters (panels.cpp): the table row's widget on side m; the typed commit (validate, undo, send);
  // a row set from text on one side or, for a simulation.* row with linkage -1, on both.
  void ParamWidget(int m, std::string_view key, int index = 0);
  std::optional<std::string> CommitParams(int m, const engine::SimulationParams& p, const std::string& field);
  std::optional<std::string> SetParamText(const scenes::ParamRow& row, int index, const std::string& value,
                                          int linkage);
  void Undo();
  // view_text.cpp: the help overlay, the joint and link names, the grid's scale.
  void DrawHelp();
  void DrawNames();
  void DrawJointNames(ImDrawList* dl);
  void RecordTrial(const Trial& t);
  // A running trial cut short by the app (a case change, a scene load): recorded as not reached, and the
  // Evaluation panel and the status JSON say why.
  void EndTrialEarly(const char* why);

  AppOptions options_;
  std::string results_error_;
  bool mouse_in_view_ = false;  ///< the system pointer is over the 3-D view and no panel wants it
  // The Evaluation panel's edit buffers for options_.results_path and options_.participant.
  std::array<char, 512> results_path_edit_{};
  std::array<char, 128> participant_edit_{};
  std::unique_ptr<Evaluation> eval_;
  Session session_;

  // View.
  FrameGeometry frame_;
  Camera default_camera_;
  Eigen::Vector2d default_camera_size_ = Eigen::Vector2d::Zero();  ///< display size default_camera_ was made for [px]
  bool camera_touched_ = false;                                    ///< rotated or zoomed since the last reset
  ViewToggles view_;
  Eigen::Vector2d grid_lo_ =
      Eigen::Vector2d::Zero();  ///< the grid's corner nearest the viewer, world [m]  ///< joint and link names (A1, A2,
                                ///< B1, B2, E, theta1, theta2) in the view
  std::vector<UndoEntry> undo_;
  bool undoing_ = false;
  std::string undo_status_;  ///< what the last undo did (or why nothing), shown in the View tab
  struct CaseLabel {
    std::string text;
    std::array<double, 4> rect;  ///< x0, y0, x1, y1 [px], outline included
    Rgba colour;
  };
  std::vector<CaseLabel> case_labels_;                  ///< the origin and target labels as drawn this frame
  std::array<std::array<double, 4>, 2> legend_rect_{};  ///< each legend box as drawn: x0, y0, x1, y1 [px]
  bool show_panels_ = true;
  int open_all_frames_ = 0;       ///< open every collapsing header for this many more frames (`panels open`)
  int open_friction_frames_ = 0;  ///< open the Friction header, scrolled to, this many more frames (`panels friction`)
  int shown_tab_ = -1;            ///< select this tab (kTab*) on the next frame (script `panels TAB`, a case)
  int current_tab_ = 0;           ///< the tab drawn in the last frame
  int last_caught_tab_ = -1;      ///< caught_ in the last frame (a new catch shows its mechanism's tab)
  bool end_note_tab_ = false;     ///< a trial ended early: show the Evaluation tab
  double panel_width_ = 430;
  // The panels' headers as last drawn (the status JSON's "panels"): its tab, its name, its rectangle on the
  // framebuffer [px] the last time it was seen, and whether it was ever seen wholly inside the window.
 public:
  struct PanelHeader {
    std::string tab, name;
    std::array<double, 4> rect{0, 0, 0, 0};  ///< x0, y0, x1, y1 [px]
    bool inside = false;
  };
  /// Where the panel's widgets run past the window's right edge [px], per tab (0 when none does).
  struct TabOverflow {
    std::string tab;
    double overflow_px = 0;
    bool seen = false;
  };
  /// Registers a header drawn now (panels.cpp's Header).
  void NoteHeader(const char* name, double x0, double y0, double x1, double y1, bool inside);

 private:
  std::vector<PanelHeader> panel_headers_;
  std::vector<TabOverflow> tab_overflow_;
  // `panels tour`: shows every tab with every header open, scrolled from top to bottom, one step a frame.
  struct Tour {
    bool active = false;
    int tab = 0;
    int step = 0;
  } tour_;

  // Pointer: from the mouse, or from the script while one runs.
  ScriptPointer pointer_;
  int caught_ = -1;                                          ///< mechanism being dragged, -1 none
  Eigen::Vector2d grab_offset_W_ = Eigen::Vector2d::Zero();  ///< E - pointer at the catch [m]
  CursorView cursor_;
  bool rotating_ = false, zooming_ = false;
  Eigen::Vector2d last_mouse_px_ = Eigen::Vector2d::Zero();

  ScriptPlayer script_;
  // The script's clock (script_player.h): the device clock of the pointer's mechanism since the script was
  // set, each mechanism's device clock at that time, the knots given (for a scene load's new devices).
  double ScriptClock(double now_s);
  void SendScriptKnot(const ScriptKnot& k);
  void PushKnot(int m, double t, const ScriptPointer& p, bool glide);
  bool script_used_ = false;
  double script_clock_ = 0;
  std::array<double, 2> script_base_{};
  std::array<const haptics::MouseDevice*, 2> script_mouse_{};
  std::deque<ScriptKnot> script_sent_;
  int script_pointer_mechanism_ = -1;
  ScriptPointer script_last_;
  std::array<double, 30> frame_intervals_{};  ///< the last frames' intervals [s] (the live pointer's delay)

  // Timing.
  int frame_index_ = 0;
  double last_now_s_ = 0;
  double first_now_s_ = 0;
  std::vector<double> frame_build_times_;
  double graphics_rate_hz_ = 0;
};

}  // namespace kinhaptics::gui
