#pragma once
// The ImGui panels as functions over what they show, as Dear ImGui's own demo windows are: the session and
// one of its sides, and the App's UI state a panel edits (ViewToggles, EvaluationPanel). What a panel asks
// of the App (the parameter widgets' commit with its undo, the header notes of the status JSON, the script's
// `panels open|friction`, the view's keys) goes through PanelUi. Call between ImGui::Begin and End.

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/evaluation/trial_recorder.h"
#include "kinhaptics/haptics/device.h"
#include "map_layers.h"
#include "session.h"

namespace kinhaptics::gui {

/// A finished (or abandoned) trial of the evaluation (paper section 4.4): what, how, and the metrics a
/// evaluation::TrialRecorder took from the loop's ticks (Session::Side::ticks: every tick, as the runner does).
struct Trial : evaluation::TrialMetrics {
  std::string case_name;
  mechanisms::MechanismKind mechanism = mechanisms::MechanismKind::kSerial;
  haptics::DeviceKind device = haptics::DeviceKind::kMouse;
  bool force_feedback = true;
  engine::Behaviour behaviour = engine::Behaviour::kKinematic;
  bool reached = false;
  bool ghost = false;  ///< the compare ghost's trial (the other behaviour from the same proxy), not the user's
};

/// What the view shows besides the mechanisms (the View panel's check boxes, the script's `layer`, the keys).
struct ViewToggles {
  MapLayerToggles layers;
  bool trajectory = true;
  bool legend = true;
  bool help = false;
  bool names = false;               ///< joint and link names (A1, A2, B1, B2, E, theta1, theta2) in the view
  bool case_points = false;         ///< the origin and target of every case, not only the chosen one
  bool link_index_colours = false;  ///< the links in the definer's colour (the paper's "manipulator colour changing")
  bool other_posture = false;       ///< the serial arm's other posture at the same E, as a ghost
};

/// The Evaluation panel's state: the App's trials and its edit buffers.
struct EvaluationPanel {
  const std::vector<Trial>& trials;
  const Trial* running;          ///< the trial being timed, or null
  const std::string& abandoned;  ///< why the last trial ended early
  std::string& participant;
  std::array<char, 128>& participant_edit;
  std::array<char, 512>& results_path_edit;
  const std::string& results_error;
};

/// What the panels ask of the App that draws them.
class PanelUi {
 public:
  virtual ~PanelUi() = default;
  /// The parameter table row's widget on side m (validated, undoable, sent: App::CommitParams).
  virtual void ParamWidget(int m, std::string_view key, int index) = 0;
  void ParamWidget(int m, std::string_view key) { ParamWidget(m, key, 0); }
  /// A header or a line drawn now, for the status JSON's "panels" (App::NoteHeader).
  virtual void NoteHeader(const char* name, double x0, double y0, double x1, double y1, bool inside) = 0;
  /// Every header open (`panels open`, the tour); the Friction header open and scrolled to (`panels friction`).
  virtual bool open_all() const = 0;
  virtual bool open_friction() const = 0;
  /// A key as the keyboard gives it (r reset view, z undo, c clear the trajectories).
  virtual void Key(char k) = 0;
  /// The results file from now on; the reason when refused (App::SetResultsPath).
  virtual std::optional<std::string> SetResultsPath(const std::string& path) = 0;
};

// The panels (panels.cpp), in the order the window shows them.
void PanelCases(PanelUi& ui, Session& session);
void PanelParameters(PanelUi& ui, const Session::Side& s);
void PanelKinematics(PanelUi& ui, Session& session, Session::Side& s);
void PanelDefiners(PanelUi& ui, const Session::Side& s);
void PanelFriction(PanelUi& ui, const Session::Side& s);
void PanelModes(PanelUi& ui, Session& session, const Session::Side& s);
void PanelBehaviour(PanelUi& ui, const Session::Side& s);
/// The compare ghost's toggle and the distance between the two end-effectors (compare_view.cpp).
void PanelCompare(Session& session, const Session::Side& s);
void PanelDevice(PanelUi& ui, Session& session, const std::string& haply_port);
void PanelEvaluation(PanelUi& ui, const Session& session, EvaluationPanel& e);
void PanelView(PanelUi& ui, ViewToggles& v, const std::string& undo_status);
void PanelRates(PanelUi& ui, const Session& session, double graphics_rate_hz,
                const std::vector<double>& frame_build_times);

}  // namespace kinhaptics::gui
