// E's path over the map of the mode E is in (the paper's Figs. 12 and 13), for `plot trajectory` and
// `compare --plot`.
#include "kinhaptics/figures/trajectory_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <sstream>

#include "kinhaptics/evaluation/report.h"
#include "kinhaptics/figures/map_image.h"
#include "kinhaptics/haptics/servo_loop.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/text/number_text.h"

namespace kinhaptics::figures {
using scenes::Obstacle;
using scenes::RunCase;
using scenes::RunOptions;
using scenes::RunSummary;
using scenes::Scene;
namespace {

namespace mech = kinhaptics::mechanisms;

constexpr Color kOriginColor{1.0, 0.90, 0.10};    // the GUI's yellow origin
constexpr Color kTargetColor{1.0, 0.45, 0.75};    // and pink target
constexpr Color kCrossingColor{0.60, 0.0, 0.60};  // a singularity crossing's x
constexpr Color kHeldColor{0.80, 0.0, 0.0};       // where a path was held
constexpr Color kObstacleFill{0.25, 0.25, 0.30, 0.55};
constexpr Color kNoFill{0, 0, 0, 0};
// Caption above a panel, tick labels and the axis label below it, room for the y tick labels between [units].
constexpr double kCaptionH = 20, kTickH = 40, kGapX = 56;
// Polylines keep at most this many points per stretch: far below a pixel apart on a panel.
constexpr std::size_t kMaxPoints = 2500;

// The mode of a panel by its index, with the figures' minus sign (U+2212).
std::string ModeName(mech::MechanismKind k, int mode) { return mech::ModeIndexText(k, mode, "\u2212"); }

// Per mechanism (mechanisms::Index order): the panels' default index, the serial singularity's curve label
// and the colour bar's label.
constexpr MapIndex kDefaultIndex[2] = {MapIndex::kJ, MapIndex::kProduct};
const char* const kSerialSingularityLabel[2] = {"singularity, det J = 0", "serial (type-1) singularity, det B = 0"};
const char* const kColourBarLabel[2] = {"index_j = |sin \u03b82| in the panel's posture",
                                        "index_a \u00d7 index_b in the panel's working mode"};

// The stretches of a path in one map mode: index ranges [begin, end) of consecutive samples.
std::vector<std::pair<std::size_t, std::size_t>> Stretches(mech::MechanismKind k, const TrajectoryPath& p, int mode) {
  std::vector<std::pair<std::size_t, std::size_t>> out;
  std::size_t i = 0;
  const std::size_t n = p.samples.size();
  while (i < n) {
    if (mech::ModeIndex(k, p.samples[i].mode) != mode) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < n && mech::ModeIndex(k, p.samples[j].mode) == mode) ++j;
    out.push_back({i, j});
    i = j;
  }
  return out;
}

MapImageOptions PanelOptions(mech::MechanismKind k, int mode, std::optional<MapIndex> index) {
  MapImageOptions opt;
  opt.layer = MapLayer::kIndex;
  opt.index = index.value_or(kDefaultIndex[mech::Index(k)]);
  opt.mode = mode;
  return opt;
}

// Whether any path has an event of this kind.
bool AnyEvent(mech::MechanismKind k, const std::vector<TrajectoryPath>& paths, TrajectoryEvent::Kind kind) {
  for (const TrajectoryPath& p : paths) {
    if (!p.mark_events) continue;
    for (const TrajectoryEvent& e : FindTrajectoryEvents(k, p)) {
      if (e.kind == kind) return true;
    }
  }
  return false;
}

}  // namespace

std::vector<TrajectoryEvent> FindTrajectoryEvents(mech::MechanismKind kind, const TrajectoryPath& path) {
  std::vector<TrajectoryEvent> out;
  for (std::size_t i = 1; i < path.samples.size(); ++i) {
    const TrajectorySample& a = path.samples[i - 1];
    const TrajectorySample& b = path.samples[i];
    if (mech::SameMode(kind, a.mode, b.mode)) continue;
    double jump = 0;
    for (int j = 0; j < mech::LinkCount(kind); ++j) jump = std::max(jump, std::abs(mech::WrapAngle(b.q[j] - a.q[j])));
    TrajectoryEvent e;
    e.kind = jump > kModeJumpRad ? TrajectoryEvent::Kind::kModeChange : TrajectoryEvent::Kind::kSingularityCrossing;
    e.sample = i;
    e.p_W = b.p_WE;
    e.from_panel_mode = mech::ModeIndex(kind, a.mode);
    e.to_panel_mode = mech::ModeIndex(kind, b.mode);
    out.push_back(e);
  }
  return out;
}

std::vector<int> TrajectoryPanelModes(mech::MechanismKind kind, const std::vector<TrajectoryPath>& paths) {
  std::vector<int> modes;
  for (const TrajectoryPath& p : paths) {
    for (const TrajectorySample& s : p.samples) {
      const int m = mech::ModeIndex(kind, s.mode);
      if (std::find(modes.begin(), modes.end(), m) == modes.end()) modes.push_back(m);
    }
  }
  return modes;
}

double TrajectoryPanelSide(const Rect& area, std::size_t panels) {
  const double n = std::max<double>(1, static_cast<double>(panels));
  return std::floor(std::min((area.w - (n - 1) * kGapX) / n, area.h - kCaptionH - kTickH));
}

std::vector<TrajectoryPanel> DrawTrajectoryPanels(Figure& fig, const Rect& area, const mech::WorkspaceMap& map,
                                                  const std::vector<TrajectoryPath>& paths,
                                                  const TrajectoryScene& scene) {
  const mech::MechanismKind kind = map.mechanism;
  const std::vector<int> modes = TrajectoryPanelModes(kind, paths);
  std::vector<TrajectoryPanel> panels;
  if (modes.empty()) return panels;
  const double side = TrajectoryPanelSide(area, modes.size());
  cairo_t* cr = fig.cairo();
  for (std::size_t k = 0; k < modes.size(); ++k) {
    const int mode = modes[k];
    const Rect r{std::round(area.x + static_cast<double>(k) * (side + kGapX)), std::round(area.y + kCaptionH), side,
                 side};
    const PlotAxes ax{r, map.box.min_W.x(), map.box.max_W.x(), map.box.min_W.y(), map.box.max_W.y()};
    panels.push_back({mode, ax});
    const MapImageOptions opt = PanelOptions(kind, mode, scene.index);
    fig.ImageXrgb(r, map.nx, map.ny, MapPanelPixels(map, opt, mode));
    DrawMapCurves(fig, map, ax, mode);

    std::string caption = std::to_string(k + 1) + ". " + ModeName(kind, mode);
    if (k == 0) caption += ": where E starts";
    TextStyle cap;
    cap.size = 12;
    cap.bold = true;
    cap.v = Align::kEnd;
    cap.max_width = side;
    fig.Text(r.x, r.y - 4, caption, cap);

    cairo_save(cr);
    cairo_rectangle(cr, r.x, r.y, r.w, r.h);
    cairo_clip(cr);
    const auto P = [&](const Eigen::Vector2d& q) { return Point{ax.X(q.x()), ax.Y(q.y())}; };
    const double px_per_m = r.w / (map.box.max_W.x() - map.box.min_W.x());
    if (scene.study_case != nullptr) {
      for (const Obstacle& o : scene.study_case->obstacles) {
        fig.Disc(P(o.p_WC), o.radius * px_per_m, kObstacleFill);
        fig.Ring(P(o.p_WC), o.radius * px_per_m, LineStyle{kInk, 1});
      }
    }
    // The origin and the target under the paths' marks (a mode change at the origin rings it).
    if (scene.study_case != nullptr) {
      for (const auto& [q, colour] : {std::pair{scene.study_case->p_WOrigin, kOriginColor},
                                      std::pair{scene.study_case->p_WTarget, kTargetColor}}) {
        fig.Disc(P(q), 6, colour);
        fig.Ring(P(q), 6, LineStyle{kInk, 1});
      }
    }
    if (scene.draw_paths) {
      for (const TrajectoryPath& p : paths) {
        for (const auto& [b, e] : Stretches(kind, p, mode)) {
          std::vector<Point> pts;
          const std::size_t stride = std::max<std::size_t>(1, (e - b) / kMaxPoints);
          for (std::size_t i = b; i < e; i += stride) pts.push_back(P(p.samples[i].p_WE));
          pts.push_back(P(p.samples[e - 1].p_WE));
          if (pts.size() == 2 && pts[0].x == pts[1].x && pts[0].y == pts[1].y) {
            fig.Disc(pts[0], p.style.width, p.style.color);  // a stretch that never moved
          } else {
            fig.Polyline(SimplifyPolyline(pts, 0.1), p.style);
          }
        }
      }
      // Events on both panels they join; where a path was held, on its last point's panel.
      for (const TrajectoryPath& p : paths) {
        if (!p.mark_events) continue;
        for (const TrajectoryEvent& ev : FindTrajectoryEvents(kind, p)) {
          if (ev.from_panel_mode != mode && ev.to_panel_mode != mode) continue;
          if (ev.kind == TrajectoryEvent::Kind::kModeChange) {
            fig.Diamond(P(ev.p_W), 11, kNoFill, LineStyle{kInk, 1.8, 0, 0, kPaper});
          } else {
            fig.Cross(P(ev.p_W), 5, LineStyle{kCrossingColor, 2.2, 0, 0, kPaper});
          }
        }
        if (!p.held_reason.empty() && !p.samples.empty() && mech::ModeIndex(kind, p.samples.back().mode) == mode) {
          const Point q = P(p.samples.back().p_WE);
          fig.FillRect({q.x - 5, q.y - 5, 10, 10}, kHeldColor);
          fig.StrokeRect({q.x - 5, q.y - 5, 10, 10}, LineStyle{kPaper, 1.2, 0, 0, kInk});
        }
      }
    }
    cairo_restore(cr);
    fig.DrawAxes(ax, "x [m]", k == 0 ? "y [m]" : "", std::nullopt, std::nullopt, false);
  }
  return panels;
}

std::vector<LegendItem> TrajectoryLegend(const mech::WorkspaceMap& map, const std::vector<TrajectoryPath>& paths,
                                         const std::vector<int>& panel_modes, const TrajectoryScene& scene) {
  const mech::MechanismKind kind = map.mechanism;
  std::vector<LegendItem> legend;
  if (scene.draw_paths) {
    for (const TrajectoryPath& p : paths) legend.push_back({p.label, LegendItem::Kind::kLine, p.style});
    if (AnyEvent(kind, paths, TrajectoryEvent::Kind::kModeChange)) {
      legend.push_back({"mode changed (the joints jump)", LegendItem::Kind::kDiamond, {}, kNoFill});
    }
    if (AnyEvent(kind, paths, TrajectoryEvent::Kind::kSingularityCrossing)) {
      legend.push_back({"singularity crossed (mode changed on its own)", LegendItem::Kind::kCross,
                        LineStyle{kCrossingColor, 2.2, 0, 0, kPaper}});
    }
    if (std::any_of(paths.begin(), paths.end(),
                    [](const TrajectoryPath& p) { return p.mark_events && !p.held_reason.empty(); })) {
      legend.push_back({"E stopped short of the target", LegendItem::Kind::kSwatch, {}, kHeldColor});
    }
  }
  if (scene.study_case != nullptr) {
    legend.push_back({"origin", LegendItem::Kind::kDot, {}, kOriginColor});
    legend.push_back({"target", LegendItem::Kind::kDot, {}, kTargetColor});
    if (!scene.study_case->obstacles.empty()) {
      legend.push_back({"obstacle", LegendItem::Kind::kSwatch, {}, kObstacleFill});
    }
  }
  // The curves the panels show (DrawMapCurves of a mode: that mode's and every mode's, no reach boundary).
  for (const auto ck :
       {mech::CurveKind::kParallelSingularity, mech::CurveKind::kSerialSingularity, mech::CurveKind::kJointLimit}) {
    if (std::none_of(map.curves.begin(), map.curves.end(), [&](const mech::Curve& cv) {
          return cv.kind == ck &&
                 (cv.mode < 0 || std::find(panel_modes.begin(), panel_modes.end(), cv.mode) != panel_modes.end());
        })) {
      continue;
    }
    const char* label = ck == mech::CurveKind::kJointLimit            ? "joint limit"
                        : ck == mech::CurveKind::kParallelSingularity ? "parallel (type-2) singularity, det A = 0"
                                                                      : kSerialSingularityLabel[mech::Index(kind)];
    legend.push_back({label, LegendItem::Kind::kLine, MapCurveStyle(ck)});
  }
  legend.push_back({"no solution in the panel's mode", LegendItem::Kind::kSwatch, {}, kUnreachableColor});
  return legend;
}

std::optional<std::string> WriteTrajectoryFigure(const engine::SimulationParams& params,
                                                 const std::vector<TrajectoryPath>& paths,
                                                 const TrajectoryFigureOptions& opt, const std::string& path,
                                                 TrajectoryFigureLayout* layout) {
  if (auto fault = CheckTrajectoryCells(opt.cells)) return ToString(*fault);
  const mech::WorkspaceMap map =
      mech::ComputeMap(params.linkage, mech::DefaultBox(params.linkage), opt.cells, opt.cells);
  const std::vector<int> modes = TrajectoryPanelModes(map.mechanism, paths);
  const double n = std::max<double>(1, static_cast<double>(modes.size()));
  constexpr double kLeft = 62, kRight = 18, kMargin = 12;
  const double side = opt.cells;
  const double width = std::max(kLeft + n * side + (n - 1) * kGapX + kRight, 560.0);
  const std::vector<LegendItem> legend = TrajectoryLegend(map, paths, modes, opt.scene);

  TextStyle title_style;
  title_style.size = 15;
  title_style.bold = true;
  title_style.max_width = width - 2 * kMargin;
  TextStyle sub_style;
  sub_style.size = 11;
  sub_style.max_width = width - 2 * kMargin;
  double title_h = 0, sub_h = 0;
  Point legend_size;
  int legend_cols = 3;
  {
    std::unique_ptr<Figure> probe;
    if (auto e = Figure::Create(path, width, 1, &probe)) return e;
    title_h = probe->MeasureText(opt.title, title_style).y;
    sub_h = probe->MeasureText(opt.subtitle, sub_style).y;
    legend_size = probe->MeasureLegend(legend, legend_cols);
    while (legend_size.x > width - 2 * kMargin && legend_cols > 1) {
      legend_size = probe->MeasureLegend(legend, --legend_cols);
    }
  }
  const double top = std::round(kMargin + title_h + 4 + sub_h + 8);
  const double panels_h = kCaptionH + side + kTickH;
  const double height = std::round(top + panels_h + 8 + legend_size.y + 30 + kMargin);

  std::unique_ptr<Figure> fig;
  if (auto e = Figure::Create(path, width, height, &fig)) return e;
  fig->Text(kMargin, kMargin, opt.title, title_style);
  fig->Text(kMargin, kMargin + title_h + 4, opt.subtitle, sub_style);
  const Rect area{kLeft, top, n * side + (n - 1) * kGapX, panels_h};
  std::vector<TrajectoryPanel> panels = DrawTrajectoryPanels(*fig, area, map, paths, opt.scene);
  const double legend_top = top + panels_h + 8;
  fig->Legend(kMargin, legend_top, legend, legend_cols);
  fig->ColorBar({kMargin, legend_top + legend_size.y + 16, std::min(260.0, width - 2 * kMargin), 8},
                kColourBarLabel[mech::Index(map.mechanism)], "singular", "safe");
  if (layout != nullptr) *layout = {width, height, std::move(panels)};
  return fig->Finish();
}

std::optional<PlotArgFault> CheckTrajectoryCells(int cells) {
  if (cells < 64 || cells > 1024) {
    return PlotArgFault{"cells", "expected 64 <= N <= 1024 cells per panel side, got " + std::to_string(cells)};
  }
  return std::nullopt;
}

std::optional<PlotArgFault> Check(const CaseTrajectoryPlot& plot) {
  if (auto fault = CheckTrajectoryCells(plot.cells)) return fault;
  if (plot.scene == nullptr || plot.study_case == nullptr) {
    return PlotArgFault{plot.scene == nullptr ? "scene" : "study_case", "expected one, got none"};
  }
  return std::nullopt;
}

namespace {

CaseTrajectoryRun RunOf(const TrajectoryPath& p, bool mode_change, const RunSummary& s) {
  return {false, mode_change, s, p.samples.size()};
}

}  // namespace

std::optional<std::string> WriteCaseTrajectoryFigure(const CaseTrajectoryPlot& plot, const std::string& path,
                                                     CaseTrajectoryFigure* figure) {
  if (auto fault = Check(plot)) return ToString(*fault);
  const Scene& scene = *plot.scene;
  const scenes::StudyCase& c = *plot.study_case;
  RunOptions o = plot.run;
  o.case_name = c.name;
  o.mechanism = c.mechanism;
  std::vector<TrajectoryPath> paths;
  std::vector<CaseTrajectoryRun> runs;
  std::ostringstream sub;
  sub << evaluation::SceneLabel(scene.path) << ", case " << c.name << (c.text.empty() ? "" : ": " + c.text);
  if (plot.trace) {
    TrajectoryPath p = *plot.trace;
    p.label = "E, the recorded trace";
    p.style = LineStyle{kInk, 2.0, 0, 0, kPaper};
    runs.push_back({true, false, {}, p.samples.size()});
    paths.push_back(std::move(p));
  } else {
    RunSummary s;
    TrajectoryPath p = RunTrajectory(scene, o, &s);
    p.label = std::string("E") + (c.mode_change ? " with the mode change" : "") + " (" + s.behaviour +
              "): " + (s.reached ? "reached" : s.stop_reason);
    p.style = LineStyle{kInk, 2.0, 0, 0, kPaper};
    runs.push_back(RunOf(p, c.mode_change.has_value() && o.apply_mode_change, s));
    sub << "; " << (s.reached ? "reached in " + CaptionNumber(s.time_s) + " s" : "not reached: " + s.stop_reason);
    paths.push_back(std::move(p));
    if (plot.without_mode_change && c.mode_change) {
      RunOptions o2 = o;
      o2.apply_mode_change = false;
      RunSummary s2;
      TrajectoryPath p2 = RunTrajectory(scene, o2, &s2);
      p2.label = std::string("E without the mode change: ") + (s2.reached ? "reached" : s2.stop_reason);
      p2.style = LineStyle{Color{0.0, 0.45, 0.70}, 2.0, 6, 4, kPaper};
      runs.push_back(RunOf(p2, false, s2));
      sub << "; without the mode change " << (s2.reached ? "reached" : "not reached: " + s2.stop_reason);
      paths.push_back(std::move(p2));
    }
  }
  TrajectoryFigureOptions opt;
  opt.cells = plot.cells;
  static const char* const kModeKind[2] = {"posture", "working mode"};  // by mechanisms::Index
  opt.title = std::string(mech::DisplayName(c.mechanism)) + ": E's path over the map of the " +
              kModeKind[mech::Index(c.mechanism)] + " it is in";
  opt.subtitle = sub.str();
  opt.scene.study_case = &c;
  TrajectoryFigureLayout layout;
  if (auto e = WriteTrajectoryFigure(scene.Setup(c.mechanism).params, paths, opt, path, &layout)) return e;
  if (figure != nullptr) *figure = {std::move(layout), std::move(runs)};
  return std::nullopt;
}

TrajectoryPath RunTrajectory(const Scene& scene, RunOptions options, RunSummary* summary) {
  TrajectoryPath path;
  options.on_tick_caught = [&path](const haptics::Snapshot& s, bool caught) {
    if (!caught) return;
    const engine::StepOutput& out = s.step;
    path.samples.push_back(
        {out.time, out.p_WE, out.mode, Eigen::Vector4d(out.q.x(), out.q.y(), out.theta3, out.theta4)});
  };
  *summary = RunCase(scene, options);
  if (!summary->reached) path.held_reason = summary->stop_reason;
  return path;
}

std::optional<std::string> ReadTrajectoryTrace(const std::string& text, TrajectoryPath* out) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) return std::string("1: expected the trace's header line, got an empty file");
  std::map<std::string, int> column;
  {
    int k = 0;
    for (std::string_view name : text::SplitList(line)) column[std::string(name)] = k++;
  }
  const char* needed[] = {"e_x",    "e_y",     "theta1",     "theta2",     "theta3",
                          "theta4", "posture", "working_s1", "working_s2", "assembly"};
  for (const char* c : needed) {
    if (!column.count(c)) return std::string("1: the header has no column ") + c + " (not a `run --trace` CSV?)";
  }
  const int time_col = column.count("time_s") ? column["time_s"] : -1;
  out->samples.clear();
  std::vector<double> v;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    v.clear();
    for (std::string_view cell : text::SplitList(line)) {
      const std::optional<double> x = text::ParseNumberCell(cell);
      if (!x) {
        return std::to_string(line_no) + ": column " + std::to_string(v.size() + 1) + ": expected a number, got '" +
               std::string(cell) + "'";
      }
      v.push_back(*x);
    }
    if (v.size() != column.size()) {
      return std::to_string(line_no) + ": expected " + std::to_string(column.size()) + " columns, got " +
             std::to_string(v.size());
    }
    const auto at = [&](const char* c) { return v[static_cast<std::size_t>(column[c])]; };
    const auto sign = [&](const char* c, int* s) {
      const double x = at(c);
      if (x != 1.0 && x != -1.0) return false;
      *s = x > 0 ? 1 : -1;
      return true;
    };
    TrajectorySample s;
    s.time = time_col >= 0 ? v[static_cast<std::size_t>(time_col)] : 0.0;
    s.p_WE = {at("e_x"), at("e_y")};
    s.q = {at("theta1"), at("theta2"), at("theta3"), at("theta4")};
    for (const char* c : {"posture", "working_s1", "working_s2", "assembly"}) {
      int sg = 0;
      if (!sign(c, &sg)) {
        return std::to_string(line_no) + ": " + c + ": expected 1 or -1, got " + std::to_string(at(c));
      }
    }
    s.mode.posture = at("posture") > 0 ? 1 : -1;
    s.mode.working = {at("working_s1") > 0 ? 1 : -1, at("working_s2") > 0 ? 1 : -1};
    s.mode.assembly = at("assembly") > 0 ? 1 : -1;
    out->samples.push_back(s);
  }
  if (out->samples.empty()) return std::string("2: the trace has no rows");
  return std::nullopt;
}

}  // namespace kinhaptics::figures
