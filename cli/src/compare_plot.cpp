// `compare --plot`: the two behaviours' paths over the workspace map, lag and force against time.
#include "compare_plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/workspace_map.h"
#include "kinhaptics/scenes/figure.h"
#include "map_image.h"

namespace kinhaptics::cli {
namespace {

namespace mech = kinhaptics::mechanisms;

// The two behaviours (Okabe-Ito blue and vermilion: apart for every colour vision), and the proxy.
constexpr Color kKinematicColor{0.0, 0.45, 0.70};
constexpr Color kDynamicColor{0.84, 0.37, 0.0};
constexpr Color kProxyColor{0.35, 0.35, 0.35};
constexpr Color kOriginColor{1.0, 0.90, 0.10};
constexpr Color kTargetColor{1.0, 0.45, 0.75};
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

std::string Mm(double m) {
  std::ostringstream os;
  os.precision(3);
  os << m * 1e3 << " mm";
  return os.str();
}

}  // namespace

std::optional<std::string> WriteCompareFigure(const Scene& scene, const StudyCase& c, const CompareResult& r,
                                              const std::string& path) {
  constexpr double kWidth = 1200, kHeight = 660;
  std::unique_ptr<Figure> fig;
  if (auto e = Figure::Create(path, kWidth, kHeight, &fig)) return e;

  // The map of the case's start mode, the active index: the serial arm's index_j, the five-bar's index_a
  // (its parallel singularity is what a flick crosses).
  const bool serial = c.mechanism == engine::MechanismKind::kSerial;
  const engine::SimulationParams& p = scene.Setup(c.mechanism).params;
  mech::WorkspaceMap map;
  const int cells = static_cast<int>(kMapCells);
  map = mech::ComputeMap(p.linkage, mech::DefaultBox(p.linkage), cells, cells);
  MapImageOptions opt;
  opt.layer = MapLayer::kIndex;
  opt.index = serial ? MapIndex::kJ : MapIndex::kA;
  opt.mode = mech::ModeIndex(c.mechanism, c.start_mode);

  std::ostringstream title;
  title << (serial ? "Serial RR arm" : "Five-bar") << ", case " << c.name << ": kinematic against dynamic, "
        << "the same scripted hand";
  fig->Text(kWidth / 2, 14, title.str(), TextStyle{15, true, kInk, Align::kCenter});
  std::ostringstream sub;
  sub << scene.path << ";  largest distance between the E paths " << Mm(r.path_distance_max_m)
      << ";  largest lag: kinematic " << Mm(r.kinematic.lag_max_m) << ", dynamic " << Mm(r.dynamic.lag_max_m);
  fig->Text(kWidth / 2, 36, sub.str(), TextStyle{11, false, kInk, Align::kCenter});

  // Left: the map with both paths.
  const Rect area{70, 80, 470, 470};
  fig->Text(area.x, area.y - 6,
            std::string("start mode, ") + (serial ? "index_j = |sin \u03b82|" : "index_a = |sin(\u03b84 \u2212 \u03b83)|") +
                " (green 1, red 0)",
            TextStyle{10, false, kInk, Align::kStart, Align::kEnd});
  fig->ImageXrgb(area, map.nx, map.ny, MapPanelPixels(map, opt, opt.mode));
  const PlotAxes ax{area, map.box.min_W.x(), map.box.max_W.x(), map.box.min_W.y(), map.box.max_W.y()};
  DrawMapCurves(*fig, map, ax, opt.mode);  // the start mode's curves, without the reach boundary
  cairo_t* cr = fig->cairo();
  cairo_save(cr);
  cairo_rectangle(cr, area.x, area.y, area.w, area.h);
  cairo_clip(cr);
  auto path_of = [&](const BehaviourFigures& f, bool proxy) {
    std::vector<Point> pts;
    for (std::size_t i = 0; i < f.samples.size(); i += Stride(f.samples.size())) {
      const Eigen::Vector2d& q = proxy ? f.samples[i].p_WProxy : f.samples[i].p_WE;
      pts.push_back({ax.X(q.x()), ax.Y(q.y())});
    }
    return pts;
  };
  fig->Polyline(path_of(r.dynamic, true), {kProxyColor, 1.2, 4});
  // The kinematic path wide under the dynamic one: where they coincide it shows as a blue rim.
  fig->Polyline(path_of(r.kinematic, false), {kKinematicColor, 5.0, 0, 0, kPaper});
  fig->Polyline(path_of(r.dynamic, false), {kDynamicColor, 2.0});
  // Where each E ended.
  for (const BehaviourFigures* f : {&r.kinematic, &r.dynamic}) {
    if (f->samples.empty()) continue;
    const Eigen::Vector2d& q = f->samples.back().p_WE;
    fig->Disc({ax.X(q.x()), ax.Y(q.y())}, 4.5, f == &r.kinematic ? kKinematicColor : kDynamicColor);
    fig->Ring({ax.X(q.x()), ax.Y(q.y())}, 4.5, {kPaper, 1});
  }
  fig->Disc({ax.X(c.p_WOrigin.x()), ax.Y(c.p_WOrigin.y())}, 6, kOriginColor);
  fig->Ring({ax.X(c.p_WOrigin.x()), ax.Y(c.p_WOrigin.y())}, 6, {kInk, 1});
  fig->Disc({ax.X(c.p_WTarget.x()), ax.Y(c.p_WTarget.y())}, 6, kTargetColor);
  fig->Ring({ax.X(c.p_WTarget.x()), ax.Y(c.p_WTarget.y())}, 6, {kInk, 1});
  cairo_restore(cr);
  fig->DrawAxes(ax, "x [m]", "y [m]", std::nullopt, std::nullopt, false);

  // Right: lag and force against time.
  const Rect lag{650, 80, 520, 190};
  const Rect force{650, 345, 520, 190};
  TimePlot(*fig, lag, r, "proxy-to-E lag [mm]", [](const CompareSample& s) { return 1e3 * s.lag; });
  TimePlot(*fig, force, r, "force sent to the hand [N]", [](const CompareSample& s) { return s.force; });

  std::vector<LegendItem> legend{
      {"E, kinematic (dot: where it ended)", LegendItem::Kind::kLine, {kKinematicColor, 5.0}},
      {"E, dynamic (dot: where it ended)", LegendItem::Kind::kLine, {kDynamicColor, 2.0}},
      {"proxy (dynamic run)", LegendItem::Kind::kLine, {kProxyColor, 1.2, 4}},
      {"origin", LegendItem::Kind::kDot, {}, kOriginColor},
      {"target", LegendItem::Kind::kDot, {}, kTargetColor},
  };
  // Every kind of curve the map shows (DrawMapCurves: the start mode's and every mode's, no reach boundary),
  // named as in the map figures, and the grey ground.
  for (const auto kind : {mech::CurveKind::kParallelSingularity, mech::CurveKind::kSerialSingularity,
                          mech::CurveKind::kJointLimit}) {
    if (std::none_of(map.curves.begin(), map.curves.end(), [&](const mech::Curve& cv) {
          return cv.kind == kind && (cv.mode < 0 || cv.mode == opt.mode);
        })) {
      continue;
    }
    const char* label = kind == mech::CurveKind::kJointLimit ? "joint limit"
                        : kind == mech::CurveKind::kParallelSingularity
                            ? "parallel (type-2) singularity, det A = 0"
                            : (serial ? "singularity, det J = 0" : "serial (type-1) singularity, det B = 0");
    legend.push_back({label, LegendItem::Kind::kLine, MapCurveStyle(kind)});
  }
  legend.push_back({"no solution in the start mode", LegendItem::Kind::kSwatch, {}, kUnreachableColor});
  fig->Legend(70, 598, legend, 3, 10);
  return fig->Finish();
}

}  // namespace kinhaptics::cli
