// `compare --plot`: the two behaviours' paths over the map of the mode E is in, lag and force against time.
#include "kinhaptics/figures/compare_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "kinhaptics/figures/figure.h"
#include "kinhaptics/figures/map_image.h"
#include "kinhaptics/figures/trajectory_plot.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::figures {
using scenes::BehaviourFigures;
using scenes::CompareResult;
using scenes::CompareSample;
using scenes::Scene;
using scenes::StudyCase;
namespace {

namespace mech = kinhaptics::mechanisms;

// The two behaviours (Okabe-Ito blue and vermilion: apart for every colour vision), and the proxy.
constexpr Color kKinematicColor{0.0, 0.45, 0.70};
constexpr Color kDynamicColor{0.84, 0.37, 0.0};
constexpr Color kProxyColor{0.35, 0.35, 0.35};
// Polylines keep at most this many points per curve (a 20 s run has 20 000 ticks): far below a pixel apart.
constexpr std::size_t kMaxPoints = 2500;
constexpr double kMapCells = 256;

std::size_t Stride(std::size_t n) { return std::max<std::size_t>(1, n / kMaxPoints); }

// A time series of the two behaviours in one plot.
template <typename Value>
void TimePlot(Figure& fig, const Rect& area, const CompareResult& r, const std::string& y_label, Value value) {
  double t1 = 0, y1 = 0;
  for (const BehaviourFigures* f : {&r.kinematic, &r.dynamic}) {
    for (const CompareSample& s : f->samples) {
      t1 = std::max(t1, s.time);
      y1 = std::max(y1, value(s));
    }
  }
  if (!(t1 > 0)) t1 = 1;
  if (!(y1 > 0)) y1 = 1;
  PlotAxes ax{area, 0, t1, 0, 1.08 * y1};
  fig.DrawAxes(ax, "time since the catch [s]", y_label);
  for (const BehaviourFigures* f : {&r.kinematic, &r.dynamic}) {
    std::vector<Point> pts;
    for (std::size_t i = 0; i < f->samples.size(); i += Stride(f->samples.size())) {
      pts.push_back({ax.X(f->samples[i].time), ax.Y(value(f->samples[i]))});
    }
    fig.Polyline(pts, {f == &r.kinematic ? kKinematicColor : kDynamicColor, 1.6});
  }
}

// The map under the paths, per mechanism (mechanisms::Index order): serial index_j; five-bar index_a, for the
// five-bar's parallel singularity is what a flick crosses.
constexpr MapIndex kCompareIndex[2] = {MapIndex::kJ, MapIndex::kA};
const char* const kCompareIndexName[2] = {"index_j = |sin \u03b82|", "index_a = |sin(\u03b84 \u2212 \u03b83)|"};

std::string Mm(double m) {
  std::ostringstream os;
  os.precision(3);
  os << m * 1e3 << " mm";
  return os.str();
}

}  // namespace

std::optional<std::string> WriteCompareFigure(const Scene& scene, const StudyCase& c, const CompareResult& r,
                                              const std::string& path, std::vector<int>* panel_modes) {
  constexpr double kWidth = 1200, kLegendTop = 598;

  // Left: both paths over the map of the mode E is in at each point, one panel per mode visited (serial
  // index_j, five-bar index_a x index_b), the proxy drawn in the panel of the dynamic E's mode.
  const engine::SimulationParams& p = scene.Setup(c.mechanism).params;
  auto path_of = [](const BehaviourFigures& f, bool proxy, const BehaviourFigures* modes_from) {
    TrajectoryPath t;
    for (std::size_t i = 0; i < f.samples.size(); ++i) {
      const CompareSample& s = f.samples[i];
      const CompareSample& m = modes_from != nullptr && i < modes_from->samples.size() ? modes_from->samples[i] : s;
      t.samples.push_back({s.time, proxy ? s.p_WProxy : s.p_WE, m.mode, m.q});
    }
    if (!f.run.reached) t.held_reason = f.run.stop_reason;
    return t;
  };
  std::vector<TrajectoryPath> paths;
  paths.push_back(path_of(r.dynamic, true, &r.dynamic));
  paths.back().label = "proxy (dynamic run)";
  paths.back().style = {kProxyColor, 1.2, 4};
  paths.back().mark_events = false;
  paths.back().held_reason.clear();
  // The kinematic path wide under the dynamic one: where they coincide it shows as a blue rim.
  paths.push_back(path_of(r.kinematic, false, nullptr));
  paths.back().label = "E, kinematic";
  paths.back().style = {kKinematicColor, 5.0, 0, 0, kPaper};
  paths.push_back(path_of(r.dynamic, false, nullptr));
  paths.back().label = "E, dynamic";
  paths.back().style = {kDynamicColor, 2.0};
  const Rect area{70, 58, 500, 512};
  const std::vector<int> modes = TrajectoryPanelModes(c.mechanism, paths);
  const int cells = static_cast<int>(std::clamp(TrajectoryPanelSide(area, modes.size()), 64.0, kMapCells));
  const mech::WorkspaceMap map = mech::ComputeMap(p.linkage, mech::DefaultBox(p.linkage), cells, cells);
  TrajectoryScene ts;
  ts.study_case = &c;
  ts.index = kCompareIndex[mech::Index(c.mechanism)];
  const std::vector<LegendItem> legend = TrajectoryLegend(map, paths, modes, ts);
  double height = 0;
  {
    std::unique_ptr<Figure> probe;  // the legend's height sets the figure's (text sizes do not depend on it)
    if (auto e = Figure::Create(path, kWidth, 1, &probe)) return e;
    height = std::ceil(kLegendTop + probe->MeasureLegend(legend, 3, 10).y + 12);
  }
  std::unique_ptr<Figure> fig;
  if (auto e = Figure::Create(path, kWidth, height, &fig)) return e;

  std::ostringstream title;
  title << mech::DisplayName(c.mechanism) << ", case " << c.name << ": kinematic against dynamic, "
        << "the same scripted hand";
  fig->Text(kWidth / 2, 12, title.str(), TextStyle{15, true, kInk, Align::kCenter});
  std::ostringstream sub;
  sub << scene.path << ";  map: " << kCompareIndexName[mech::Index(c.mechanism)]
      << " (green 1, red 0);  largest distance between the E paths " << Mm(r.path_distance_max_m)
      << ";  largest lag: kinematic " << Mm(r.kinematic.lag_max_m) << ", dynamic " << Mm(r.dynamic.lag_max_m);
  fig->Text(kWidth / 2, 32, sub.str(), TextStyle{11, false, kInk, Align::kCenter});
  DrawTrajectoryPanels(*fig, area, map, paths, ts);
  if (panel_modes != nullptr) *panel_modes = modes;

  // Right: lag and force against time.
  const Rect lag{650, 80, 520, 190};
  const Rect force{650, 345, 520, 190};
  TimePlot(*fig, lag, r, "proxy-to-E lag [mm]", [](const CompareSample& s) { return 1e3 * s.lag; });
  TimePlot(*fig, force, r, "force sent to the hand [N]", [](const CompareSample& s) { return s.force; });

  fig->Legend(70, kLegendTop, legend, 3, 10);
  return fig->Finish();
}

}  // namespace kinhaptics::figures
