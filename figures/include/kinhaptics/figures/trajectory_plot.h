#pragma once
// The figure of `kinhaptics plot trajectory`: E's path drawn over the map of the mode E is in at each point
// (the paper's Figs. 12 and 13): one panel per mode the path visits, in the order first visited, each the index layer
// of that mode (its unreachable region grey), its singular curves and joint limits, and only the stretches of the paths
// that lie in that mode; mode changes, singularity crossings, where a path was held, the origin, the target
// and the case's obstacles marked. `plot trajectory` draws one case's paths, `compare --plot` its two
// behaviours' through DrawTrajectoryPanels.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/figures/figure.h"
#include "kinhaptics/figures/map_image.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/mechanisms/workspace_map.h"
#include "kinhaptics/scenes/runner.h"
#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::figures {

/// One point of a path: where E was, in which mode, with which joint angles.
struct TrajectorySample {
  double time = 0;                                 ///< [s]
  Eigen::Vector2d p_WE = Eigen::Vector2d::Zero();  ///< [m]
  mechanisms::Mode mode;                           ///< the configuration's mode
  Eigen::Vector4d q = Eigen::Vector4d::Zero();     ///< theta1..theta4 [rad] (serial: theta3, theta4 unused)
};

/// A path and how it is drawn.
struct TrajectoryPath {
  std::string label;                      ///< legend text
  LineStyle style;                        ///< its line
  std::vector<TrajectorySample> samples;  ///< in time order
  /// Where the run stopped other than at the target ("blocked", "timeout", ...): its last point is marked
  /// with the reason; empty: reached (or not known, for a trace).
  std::string held_reason;
  bool mark_events = true;  ///< false: no marks of its own (a proxy path drawn in E's modes)
};

/// A change of mode between two consecutive samples of a path. Commanded (the runner's or the student's
/// click): the joints jump to the other branch (some |delta theta| > kModeJumpRad between the samples);
/// a singularity crossing: the configuration moves on continuously into the other branch.
inline constexpr double kModeJumpRad = 0.3;
struct TrajectoryEvent {
  enum class Kind { kModeChange, kSingularityCrossing } kind = Kind::kModeChange;
  std::size_t sample = 0;  ///< first sample in the new mode
  Eigen::Vector2d p_W = Eigen::Vector2d::Zero();
  int from_panel_mode = 0, to_panel_mode = 0;  ///< map mode indices (ModeIndex)
};
std::vector<TrajectoryEvent> FindTrajectoryEvents(mechanisms::MechanismKind kind, const TrajectoryPath& path);

/// The map modes the paths visit, in the order first visited (the panels).
std::vector<int> TrajectoryPanelModes(mechanisms::MechanismKind kind, const std::vector<TrajectoryPath>& paths);

/// What the panels need besides the paths.
struct TrajectoryScene {
  const scenes::StudyCase* study_case = nullptr;  ///< origin, target, obstacles (none drawn when null)
  /// The index the panels colour; default: serial index_j, five-bar index_a x index_b (the aspects' index).
  std::optional<MapIndex> index;
  bool draw_paths = true;  ///< false: the ground alone (the tests look under the paths)
};

/// Where a panel landed (for the tests: the map's cell pixels of panel k lie in area one to one).
struct TrajectoryPanel {
  int mode = 0;
  PlotAxes axes;
};

/// The side of each of `panels` square panels DrawTrajectoryPanels lays in `area` [units, whole].
double TrajectoryPanelSide(const Rect& area, std::size_t panels);
/// Draws the panels side by side in `area` (each square, as wide as fits), captions above them; returns the
/// panels. `map` must be the case's linkage's map.
std::vector<TrajectoryPanel> DrawTrajectoryPanels(Figure& fig, const Rect& area, const mechanisms::WorkspaceMap& map,
                                                  const std::vector<TrajectoryPath>& paths,
                                                  const TrajectoryScene& scene);
/// The legend entries of what DrawTrajectoryPanels drew (paths, markers present, curves, the grey ground).
std::vector<LegendItem> TrajectoryLegend(const mechanisms::WorkspaceMap& map, const std::vector<TrajectoryPath>& paths,
                                         const std::vector<int>& panel_modes, const TrajectoryScene& scene);

struct TrajectoryFigureOptions {
  std::string title, subtitle;
  int cells = 300;  ///< map cells per panel side (one pixel or point each)
  TrajectoryScene scene;
};
struct TrajectoryFigureLayout {
  double width = 0, height = 0;
  std::vector<TrajectoryPanel> panels;
};
/// The panels' side: 64 <= cells <= 1024; the fault names the field "cells".
std::optional<PlotArgFault> CheckTrajectoryCells(int cells);
/// The whole figure (title, panels, legend) written to path (format by extension); the reason on failure
/// (options.cells out of range: CheckTrajectoryCells' fault).
std::optional<std::string> WriteTrajectoryFigure(const engine::SimulationParams& params,
                                                 const std::vector<TrajectoryPath>& paths,
                                                 const TrajectoryFigureOptions& options, const std::string& path,
                                                 TrajectoryFigureLayout* layout = nullptr);

/// `plot trajectory`'s figure of one study case (Figs. 12 and 13): E's path of the case's scripted run (solid,
/// ink on a paper casing), or of a recorded trace instead; with without_mode_change and a case that has a mode
/// change, also the run without it (dashed blue) to where E was held. Titled with the mechanism and the kind of
/// mode the panels show; the subtitle names the scene, the case and how each run ended.
struct CaseTrajectoryPlot {
  const scenes::Scene* scene = nullptr;           ///< not null
  const scenes::StudyCase* study_case = nullptr;  ///< one of scene's cases, not null
  /// How the case is run (behaviour, ...); its case_name and mechanism are study_case's whatever they hold.
  scenes::RunOptions run;
  std::optional<TrajectoryPath> trace;  ///< a recorded trace (ReadTrajectoryTrace) drawn instead of a run
  bool without_mode_change = false;     ///< also the run without the case's mode change (Fig. 13)
  int cells = 300;                      ///< map cells per panel side: CheckTrajectoryCells
};
std::optional<PlotArgFault> Check(const CaseTrajectoryPlot& plot);
/// One path drawn and where it came from.
struct CaseTrajectoryRun {
  bool from_trace = false;
  bool mode_change = false;    ///< the run applied the case's mode change (false for a trace)
  scenes::RunSummary summary;  ///< the run's (default for a trace)
  std::size_t samples = 0;     ///< the path's samples
};
struct CaseTrajectoryFigure {
  TrajectoryFigureLayout layout;
  std::vector<CaseTrajectoryRun> runs;  ///< in the legend's order
};
/// Checks the arguments (ToString of the fault when bad), runs the case (throws as RunCase does) or takes
/// the trace, draws and writes the figure to path (the reason when it cannot be written). figure (optional)
/// receives the layout and the runs.
std::optional<std::string> WriteCaseTrajectoryFigure(const CaseTrajectoryPlot& plot, const std::string& path,
                                                     CaseTrajectoryFigure* figure = nullptr);

/// Runs the case (RunCase) and keeps E's path from the catch on; the path's held_reason is the stop reason
/// when the target was not reached. Throws as RunCase does.
TrajectoryPath RunTrajectory(const scenes::Scene& scene, scenes::RunOptions options, scenes::RunSummary* summary);

/// Reads a `run --trace` CSV (its header names the columns; e_x, e_y, theta1..theta4, posture, working_s1,
/// working_s2 and assembly are needed, time_s is used when present) into a path; the reason ("LINE: ...")
/// when it cannot.
std::optional<std::string> ReadTrajectoryTrace(const std::string& text, TrajectoryPath* path);

}  // namespace kinhaptics::figures
