#include "kinhaptics/figures/paper_plot.h"

#include <algorithm>
#include <memory>
#include <vector>

#include "kinhaptics/figures/map_image.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/mechanisms/param_fault.h"

namespace kinhaptics::figures {
namespace {

namespace mech = kinhaptics::mechanisms;

constexpr double kW = kPaperPlotWidth, kH = kPaperPlotHeight;

// The titles' and faults' numbers (CaptionNumber), short for the many below.
std::string Num(double v) { return CaptionNumber(v); }

// The title in bold and the subtitle under it, both wrapped to the figure's width.
void Title(Figure& fig, const std::string& title, const std::string& subtitle) {
  TextStyle t;
  t.size = 15;
  t.bold = true;
  t.max_width = fig.width() - 24;
  const Rect r = fig.Text(12, 10, title, t);
  TextStyle s;
  s.size = 11;
  s.max_width = fig.width() - 24;
  fig.Text(12, r.y + r.h + 2, subtitle, s);
}

// Creates the figure and draws into it; the fault, the creation's or the write's error text.
template <class Draw>
std::optional<std::string> Write(const std::optional<PlotArgFault>& fault, const std::string& path, double width,
                                 double height, FigureSize* size, const Draw& draw) {
  if (fault) return ToString(*fault);
  std::unique_ptr<Figure> fig;
  if (auto e = Figure::Create(path, width, height, &fig)) return e;
  draw(*fig);
  if (size != nullptr) *size = {fig->width(), fig->height()};
  return fig->Finish();
}

mech::JointLimit Enabled(mech::JointLimit stops) {
  stops.enabled = true;
  return stops;
}

void DrawLimitIndex(Figure& fig, const LimitIndexPlot& a) {
  const mech::JointLimit lim = Enabled(a.stops);
  Title(fig, "Joint-limit index (paper Fig. 3)",
        "stops min = " + Num(lim.min) + ", max = " + Num(lim.max) + " rad, margin w = " + Num(a.margin) +
            " rad; index = clamp(1 \u2212 dist / w, 0, 1), dist = min(\u03b8 \u2212 min, max \u2212 \u03b8)");
  const double pad = 0.25 * (lim.max - lim.min);
  PlotAxes ax{{70, 84, kW - 100, kH - 164}, lim.min - pad, lim.max + pad, 0, 1.05};
  // Beyond the stops: shaded.
  fig.FillRect({ax.X(ax.x0), ax.area.y, ax.X(lim.min) - ax.X(ax.x0), ax.area.h}, Color{0.9, 0.9, 0.9});
  fig.FillRect({ax.X(lim.max), ax.area.y, ax.X(ax.x1) - ax.X(lim.max), ax.area.h}, Color{0.9, 0.9, 0.9});
  fig.DrawAxes(ax, "joint angle \u03b8 [rad]", "index [-]", std::nullopt, std::vector<double>{0, 0.25, 0.5, 0.75, 1});
  std::vector<Point> index, definer;
  for (int k = 0; k <= 800; ++k) {
    const double q = ax.x0 + (ax.x1 - ax.x0) * k / 800.0;
    const double i = mech::JointLimitIndex(q, lim, a.margin);
    index.push_back({ax.X(q), ax.Y(i)});
    definer.push_back({ax.X(q), ax.Y(1 - i)});
  }
  const LineStyle definer_line{Color{0.0, 0.45, 0.70}, 1.5, 6};
  const LineStyle index_line{kParallelSingularColor, 2.5};
  fig.Polyline(definer, definer_line);
  fig.Polyline(index, index_line);
  for (double s : {lim.min, lim.max})
    fig.Polyline({{ax.X(s), ax.area.y}, {ax.X(s), ax.area.y + ax.area.h}}, {kInk, 1.5});
  for (double s : {lim.min + a.margin, lim.max - a.margin}) {
    fig.Polyline({{ax.X(s), ax.area.y}, {ax.X(s), ax.area.y + ax.area.h}}, {Color{0.5, 0.5, 0.5}, 1, 3});
  }
  TextStyle note;
  note.size = 10;
  note.h = Align::kCenter;
  fig.Text(ax.X(lim.min), ax.area.y - 14, "min", note);
  fig.Text(ax.X(lim.max), ax.area.y - 14, "max", note);
  note.h = Align::kStart;
  fig.Text(ax.X(lim.min + a.margin) + 3, ax.area.y + ax.area.h * 0.45, "min + w", note);
  note.h = Align::kEnd;
  fig.Text(ax.X(lim.max - a.margin) - 3, ax.area.y + ax.area.h * 0.45, "max \u2212 w", note);
  fig.Legend(12, kH - 34,
             {{"joint-limit index", LegendItem::Kind::kLine, index_line},
              {"boundary definer d = 1 \u2212 index", LegendItem::Kind::kLine, definer_line},
              {"beyond the stops", LegendItem::Kind::kSwatch, {}, Color{0.9, 0.9, 0.9}}},
             3);
}

void DrawFriction(Figure& fig, const mech::FrictionLaw& law) {
  Title(fig, "Friction force F(d) (paper Fig. 11)",
        "c = " + Num(law.c) + " N, f1 = " + Num(law.f1) + ", f2 = " + Num(law.f2) +
            "; the force opposes the end-effector's velocity, F = \u2212F(d) sgn(v)");
  // F's axis starts below 0, so that the definer's colour band along the bottom lies under F = 0 (the law's
  // value above f1), not on it.
  PlotAxes ax{{70, 84, kW - 100, kH - 164}, 0, 1, -law.c * 0.08, law.c * 1.1};
  // The definer's colour under the curve: the cue colour of the cursor and trajectory.
  for (int k = 0; k < 100; ++k) {
    const double d0 = k / 100.0;
    fig.FillRect({ax.X(d0), ax.area.y + ax.area.h - 7, ax.X(d0 + 0.01) - ax.X(d0) + 0.5, 6}, DefinerColor(d0 + 0.005));
  }
  fig.DrawAxes(ax, "boundary definer d [-] (0 dangerous, 1 safe)", "F(d) [N]", std::nullopt, NiceTicks(0, law.c * 1.1));
  std::vector<Point> curve;
  for (int k = 0; k <= 1000; ++k) {
    const double d = k / 1000.0;
    curve.push_back({ax.X(d), ax.Y(mech::FrictionMagnitude(law, d))});
  }
  const LineStyle line{kParallelSingularColor, 2.5};
  fig.Polyline(curve, line);
  TextStyle note;
  note.size = 10;
  note.h = Align::kCenter;
  for (double f : {law.f2, law.f1}) {
    fig.Polyline({{ax.X(f), ax.area.y}, {ax.X(f), ax.area.y + ax.area.h}}, {Color{0.5, 0.5, 0.5}, 1, 3});
  }
  fig.Text(ax.X(law.f2), ax.area.y - 14, "f2", note);
  fig.Text(ax.X(law.f1), ax.area.y - 14, "f1", note);
  fig.Legend(12, kH - 34,
             {{"F(d)", LegendItem::Kind::kLine, line},
              {"the definer's cue colour", LegendItem::Kind::kSwatch, {}, DefinerColor(0.3)}},
             2);
}

// The five-bar in configuration c on ax: the base dashed, the legs in `link`, the joints, P, their names.
void DrawFiveBar(Figure& fig, const PlotAxes& ax, const mech::FiveBar& fb, const mech::FiveBarConfig& c,
                 const Color& link) {
  const mech::LinkagePoints pts = mech::JointPoints(fb, Eigen::Vector4d(c.theta1, c.theta2, c.theta3, c.theta4));
  const Eigen::Vector2d a1 = pts.base[0], a2 = pts.base[1], b1 = pts.elbow[0], b2 = pts.elbow[1], p = pts.e;
  auto P = [&](const Eigen::Vector2d& v) { return Point{ax.X(v.x()), ax.Y(v.y())}; };
  fig.Polyline({P(a1), P(a2)}, {Color{0.5, 0.5, 0.5}, 3, 5});
  fig.Polyline({P(a1), P(b1), P(p), P(b2), P(a2)}, {link, 4});
  for (const auto& j : {a1, a2, b1, b2}) fig.Disc(P(j), 4.5, kInk);
  fig.Disc(P(p), 6, kParallelSingularColor);
  TextStyle label;
  label.size = 10;
  label.v = Align::kEnd;
  fig.Text(P(a1).x + 5, P(a1).y - 3, "A1", label);
  fig.Text(P(a2).x + 5, P(a2).y - 3, "A2", label);
  fig.Text(P(b1).x + 5, P(b1).y - 3, "B1", label);
  fig.Text(P(b2).x + 5, P(b2).y - 3, "B2", label);
  fig.Text(P(p).x + 7, P(p).y - 3, "P", label);
}

// A square view of side `side` centred on (cx, cy) [m] around the base and the joints of every
// configuration, 15 % margin.
struct View {
  double cx = 0, cy = 0, side = 0;
  PlotAxes On(const Rect& area) const { return {area, cx - side / 2, cx + side / 2, cy - side / 2, cy + side / 2}; }
};
View ViewAround(const mech::FiveBar& fb, const std::vector<mech::FiveBarConfig>& configs) {
  double x0 = 0, x1 = fb.l0, y0 = 0, y1 = 0;
  for (const auto& c : configs) {
    const mech::LinkagePoints j = mech::JointPoints(fb, Eigen::Vector4d(c.theta1, c.theta2, c.theta3, c.theta4));
    for (const Eigen::Vector2d& p : {j.elbow[0], j.elbow[1], j.e}) {
      x0 = std::min(x0, p.x());
      x1 = std::max(x1, p.x());
      y0 = std::min(y0, p.y());
      y1 = std::max(y1, p.y());
    }
  }
  return {(x0 + x1) / 2, (y0 + y1) / 2, 1.15 * std::max(x1 - x0, y1 - y0)};
}

// A panel's caption, bold, standing on the panel's top-left corner.
void Caption(Figure& fig, const PlotAxes& ax, const std::string& text) {
  TextStyle cap;
  cap.size = 12;
  cap.bold = true;
  cap.v = Align::kEnd;
  fig.Text(ax.area.x, ax.area.y - 4, text, cap);
}

// The two direct solutions (assembly +1, -1) at theta; empty when either cannot assemble.
std::vector<mech::FiveBarConfig> AssemblyConfigs(const AssemblyPlot& a) {
  const auto up = mech::SolveDirect(a.five_bar, a.theta, 1), down = mech::SolveDirect(a.five_bar, a.theta, -1);
  if (!up || !down) return {};
  return {*up, *down};
}

// The four inverse solutions at p_W in kWorkingModes order; empty when a leg cannot reach.
std::vector<mech::FiveBarConfig> WorkingModeConfigs(const WorkingModesPlot& a) {
  std::vector<mech::FiveBarConfig> configs;
  for (const mech::WorkingMode& m : mech::kWorkingModes) {
    const auto c = mech::SolveInverse(a.five_bar, a.p_W, m);
    if (!c) return {};
    configs.push_back(*c);
  }
  return configs;
}

void DrawAssembly(Figure& fig, const AssemblyPlot& a, const std::vector<mech::FiveBarConfig>& configs) {
  Title(fig, "The two assembly modes (paper Fig. 6)",
        LinkageTitle(a.five_bar) + ", the same actuated angles \u03b81 = " + Num(a.theta.x()) + ", \u03b82 = " +
            Num(a.theta.y()) + " rad: two direct solutions, sign sin(\u03b84 \u2212 \u03b83) = +1 and \u22121");
  // A common square view around both configurations.
  const View v = ViewAround(a.five_bar, configs);
  const double panel = std::min((kW - 150) / 2, kH - 150);
  for (int k = 0; k < 2; ++k) {
    const mech::FiveBarConfig& c = configs[static_cast<std::size_t>(k)];
    const PlotAxes ax = v.On({70 + k * (panel + 60), 90, panel, panel});
    fig.DrawAxes(ax, "x [m]", "y [m]");
    DrawFiveBar(fig, ax, a.five_bar, c, k == 0 ? kMouseColor : kStylusColor);
    Caption(fig, ax,
            std::string("assembly mode ") + (k == 0 ? "+1" : "\u22121") + ", index_a = " + Num(mech::IndexA(c)));
  }
}

constexpr double kModePanel = 250, kModeGap = 70, kModeTop = 86;

void DrawWorkingModes(Figure& fig, const WorkingModesPlot& a, const std::vector<mech::FiveBarConfig>& configs) {
  Title(fig, "The four working modes (paper Fig. 5)",
        LinkageTitle(a.five_bar) + ", the same P = (" + Num(a.p_W.x()) + ", " + Num(a.p_W.y()) +
            ") m: four inverse solutions, (sign sin(\u03b83 \u2212 \u03b81), sign sin(\u03b84 \u2212 \u03b82))");
  const View v = ViewAround(a.five_bar, configs);
  for (std::size_t k = 0; k < configs.size(); ++k) {
    const mech::WorkingMode m = mech::kWorkingModes[k];
    const double x = 70 + static_cast<double>(k % 2) * (kModePanel + kModeGap),
                 y = kModeTop + static_cast<double>(k / 2) * (kModePanel + 66);
    const PlotAxes ax = v.On({x, y, kModePanel, kModePanel});
    fig.DrawAxes(ax, "x [m]", "y [m]");
    DrawFiveBar(fig, ax, a.five_bar, configs[k], AspectTint(k));
    Caption(fig, ax,
            std::string("working mode (") + (m.s1 > 0 ? "+" : "\u2212") + "," + (m.s2 > 0 ? "+" : "\u2212") +
                "): index_a " + Num(mech::IndexA(configs[k])) + ", index_b " + Num(mech::IndexB(configs[k])));
  }
}

}  // namespace

std::optional<PlotArgFault> Check(const LimitIndexPlot& plot) {
  const mech::JointLimit lim = Enabled(plot.stops);
  if (auto e = mech::ValidateJointLimit(lim)) return PlotArgFault{"stops", *e};
  if (!(plot.margin > 0 && plot.margin <= (lim.max - lim.min) / 2)) {
    return PlotArgFault{"margin", "expected 0 < w <= (max - min) / 2 = " + Num((lim.max - lim.min) / 2) + " rad, got " +
                                      Num(plot.margin)};
  }
  return std::nullopt;
}

std::optional<PlotArgFault> Check(const FrictionPlot& plot) {
  if (auto e = mech::Validate(plot.law)) return PlotArgFault{"law", mech::ToString(*e)};
  return std::nullopt;
}

std::optional<PlotArgFault> Check(const AssemblyPlot& plot) {
  if (auto e = mech::Validate(plot.five_bar)) return PlotArgFault{"five_bar", mech::ToString(*e)};
  if (AssemblyConfigs(plot).empty()) {
    return PlotArgFault{"theta", "the five-bar cannot assemble at theta1, theta2 = " + Num(plot.theta.x()) + "," +
                                     Num(plot.theta.y()) + " rad (|B1 B2| outside [|l3 - l4|, l3 + l4])"};
  }
  return std::nullopt;
}

std::optional<PlotArgFault> Check(const WorkingModesPlot& plot) {
  if (auto e = mech::Validate(plot.five_bar)) return PlotArgFault{"five_bar", mech::ToString(*e)};
  if (WorkingModeConfigs(plot).empty()) {
    return PlotArgFault{"p_W", "P = " + Num(plot.p_W.x()) + "," + Num(plot.p_W.y()) +
                                   " m is out of reach of a leg (|A_i P| outside [|l_i - l_(i+2)|, l_i + l_(i+2)]): "
                                   "no four working modes there"};
  }
  return std::nullopt;
}

std::optional<std::string> WriteLimitIndexFigure(const LimitIndexPlot& plot, const std::string& path,
                                                 FigureSize* size) {
  return Write(Check(plot), path, kW, kH, size, [&](Figure& fig) { DrawLimitIndex(fig, plot); });
}

std::optional<std::string> WriteFrictionFigure(const FrictionPlot& plot, const std::string& path, FigureSize* size) {
  return Write(Check(plot), path, kW, kH, size, [&](Figure& fig) { DrawFriction(fig, plot.law); });
}

std::optional<std::string> WriteAssemblyFigure(const AssemblyPlot& plot, const std::string& path, FigureSize* size) {
  return Write(Check(plot), path, kW, kH, size, [&](Figure& fig) { DrawAssembly(fig, plot, AssemblyConfigs(plot)); });
}

std::optional<std::string> WriteWorkingModesFigure(const WorkingModesPlot& plot, const std::string& path,
                                                   FigureSize* size) {
  return Write(Check(plot), path, 70 + 2 * kModePanel + kModeGap + 30, kModeTop + 2 * (kModePanel + 66) + 10, size,
               [&](Figure& fig) { DrawWorkingModes(fig, plot, WorkingModeConfigs(plot)); });
}

}  // namespace kinhaptics::figures
