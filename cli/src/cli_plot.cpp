// `kinhaptics plot (limit-index|friction|assembly|trajectory) ... --out FILE.(png|svg|pdf)`: the paper's line
// figures: Fig. 3 (the joint-limit index against the joint angle), Fig. 11 (the friction law F(d)), Fig. 6 (the
// five-bar's two assembly modes for the same actuated angles), and Figs. 12 and 13 (E's path of a study case
// over the map of the mode E is in). A JSON summary on stdout.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "cli_params.h"
#include "cli_verbs.h"
#include "kinhaptics/evaluation/report.h"
#include "kinhaptics/figures/figure.h"
#include "kinhaptics/figures/trajectory_plot.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/friction.h"
#include "kinhaptics/mechanisms/joint_limits.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/scenes/params.h"
#include "kinhaptics/scenes/runner.h"
#include "kinhaptics/scenes/scene.h"
#include "kinhaptics/text/input_file.h"

namespace kinhaptics::cli {
using evaluation::SceneLabel;
using figures::Align;
using figures::AspectTint;
using figures::Color;
using figures::DefinerColor;
using figures::Figure;
using figures::FigureFormatName;
using figures::FigureFormatOf;
using figures::kInk;
using figures::kMouseColor;
using figures::kPaper;
using figures::kParallelSingularColor;
using figures::kStylusColor;
using figures::LegendItem;
using figures::LineStyle;
using figures::NiceTicks;
using figures::PlotAxes;
using figures::Point;
using figures::ReadTrajectoryTrace;
using figures::Rect;
using figures::RunTrajectory;
using figures::TextStyle;
using figures::TrajectoryFigureLayout;
using figures::TrajectoryFigureOptions;
using figures::TrajectoryPanel;
using figures::TrajectoryPath;
using figures::WriteTrajectoryFigure;
using scenes::RunCase;
using scenes::RunOptions;
using scenes::RunSummary;
using scenes::Scene;
using scenes::StudyCase;
using text::kMaxResultsFileBytes;
using text::ReadInputFile;
namespace {

namespace mech = kinhaptics::mechanisms;
using nlohmann::json;

constexpr double kW = 640, kH = 420;  // figure size [px for PNG, pt for SVG / PDF]

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

void CheckOut(const std::string& out) {
  if (out.empty() || !FigureFormatOf(out)) {
    throw CLI::ValidationError("--out", "expected a file name ending in .png, .svg or .pdf, got '" + out + "'");
  }
}

int Finish(Figure& fig, const std::string& out, const char* what) {
  if (auto e = fig.Finish()) {
    std::cerr << "kinhaptics: " << *e << "\n";
    return kExitFailure;
  }
  std::cout << json{{"figure", what},
                    {"out", out},
                    {"format", FigureFormatName(fig.format())},
                    {"width", fig.width()},
                    {"height", fig.height()}}
                   .dump()
            << "\n";
  return kExitOk;
}

std::unique_ptr<Figure> Open(const std::string& out, double w, double h) {
  std::unique_ptr<Figure> fig;
  if (auto e = Figure::Create(out, w, h, &fig)) throw CLI::ValidationError("--out", *e);
  return fig;
}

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

// Fig. 3: index = clamp(1 - dist / w, 0, 1) against theta, with the stops and the margin marked.
struct LimitArgs {
  std::string joint_limits = "-1.57,1.57", out;
  double margin = 0.15;
};
// The joint drawn is the serial arm's joint 1 (the paper's Fig. 2 (b) limits it): its stops are read through
// that row of the table, so that a bad value's line names the key a scene would take it under, as `map
// --joint-limits` does.
FlagKeys LimitIndexKeys() { return KeysOf(mech::ParamId::kJointLimit).first(1); }
int PlotLimitIndex(const LimitArgs& a) {
  engine::SimulationParams params;
  params.linkage = mech::SerialArm{};
  SetRowsFromFlag("--joint-limits", LimitIndexKeys(), a.joint_limits, params);
  const mech::JointLimit lim = mech::Limits(params.linkage)[0];
  // The range, said as the serial arm's validator says it (`map serial --joint-limits 1,0`).
  if (auto e = mech::ValidateJointLimit(lim)) throw std::invalid_argument(std::string(LimitIndexKeys()[0]) + " " + *e);
  if (!(a.margin > 0 && a.margin <= (lim.max - lim.min) / 2)) {
    throw CLI::ValidationError("--margin", "expected 0 < w <= (max - min) / 2 = " + Num((lim.max - lim.min) / 2) +
                                               " rad, got " + Num(a.margin));
  }
  CheckOut(a.out);
  auto fig = Open(a.out, kW, kH);
  Title(*fig, "Joint-limit index (paper Fig. 3)",
        "stops min = " + Num(lim.min) + ", max = " + Num(lim.max) + " rad, margin w = " + Num(a.margin) +
            " rad; index = clamp(1 \u2212 dist / w, 0, 1), dist = min(\u03b8 \u2212 min, max \u2212 \u03b8)");
  const double pad = 0.25 * (lim.max - lim.min);
  PlotAxes ax{{70, 84, kW - 100, kH - 164}, lim.min - pad, lim.max + pad, 0, 1.05};
  // Beyond the stops: shaded.
  fig->FillRect({ax.X(ax.x0), ax.area.y, ax.X(lim.min) - ax.X(ax.x0), ax.area.h}, Color{0.9, 0.9, 0.9});
  fig->FillRect({ax.X(lim.max), ax.area.y, ax.X(ax.x1) - ax.X(lim.max), ax.area.h}, Color{0.9, 0.9, 0.9});
  fig->DrawAxes(ax, "joint angle \u03b8 [rad]", "index [-]", std::nullopt, std::vector<double>{0, 0.25, 0.5, 0.75, 1});
  std::vector<Point> index, definer;
  for (int k = 0; k <= 800; ++k) {
    const double q = ax.x0 + (ax.x1 - ax.x0) * k / 800.0;
    const double i = mech::JointLimitIndex(q, lim, a.margin);
    index.push_back({ax.X(q), ax.Y(i)});
    definer.push_back({ax.X(q), ax.Y(1 - i)});
  }
  const LineStyle definer_line{Color{0.0, 0.45, 0.70}, 1.5, 6};
  const LineStyle index_line{kParallelSingularColor, 2.5};
  fig->Polyline(definer, definer_line);
  fig->Polyline(index, index_line);
  for (double s : {lim.min, lim.max})
    fig->Polyline({{ax.X(s), ax.area.y}, {ax.X(s), ax.area.y + ax.area.h}}, {kInk, 1.5});
  for (double s : {lim.min + a.margin, lim.max - a.margin}) {
    fig->Polyline({{ax.X(s), ax.area.y}, {ax.X(s), ax.area.y + ax.area.h}}, {Color{0.5, 0.5, 0.5}, 1, 3});
  }
  TextStyle note;
  note.size = 10;
  note.h = Align::kCenter;
  fig->Text(ax.X(lim.min), ax.area.y - 14, "min", note);
  fig->Text(ax.X(lim.max), ax.area.y - 14, "max", note);
  note.h = Align::kStart;
  fig->Text(ax.X(lim.min + a.margin) + 3, ax.area.y + ax.area.h * 0.45, "min + w", note);
  note.h = Align::kEnd;
  fig->Text(ax.X(lim.max - a.margin) - 3, ax.area.y + ax.area.h * 0.45, "max \u2212 w", note);
  fig->Legend(12, kH - 34,
              {{"joint-limit index", LegendItem::Kind::kLine, index_line},
               {"boundary definer d = 1 \u2212 index", LegendItem::Kind::kLine, definer_line},
               {"beyond the stops", LegendItem::Kind::kSwatch, {}, Color{0.9, 0.9, 0.9}}},
              3);
  return Finish(*fig, a.out, "limit-index");
}

// Fig. 11: F(d) = 0 above f1, c (f1 - d) / (f1 - f2) between, c at and below f2.
struct FrictionArgs {
  std::string c = "1.5", f1 = "0.5", f2 = "0.1", out;
};
int PlotFriction(const FrictionArgs& a) {
  engine::SimulationParams params;
  SetRowsFromFlag("--c", KeysOf(mech::ParamId::kFrictionC), a.c, params);
  SetRowsFromFlag("--f1", KeysOf(mech::ParamId::kFrictionF1), a.f1, params);
  SetRowsFromFlag("--f2", KeysOf(mech::ParamId::kFrictionF2), a.f2, params);
  const mech::FrictionLaw law = params.friction;
  if (auto e = mech::Validate(law))
    throw CLI::ValidationError("--c/--f1/--f2", scenes::FaultText(*e, engine::MechanismKind::kSerial));
  CheckOut(a.out);
  auto fig = Open(a.out, kW, kH);
  Title(*fig, "Friction force F(d) (paper Fig. 11)",
        "c = " + Num(law.c) + " N, f1 = " + Num(law.f1) + ", f2 = " + Num(law.f2) +
            "; the force opposes the end-effector's velocity, F = \u2212F(d) sgn(v)");
  // F's axis starts below 0, so that the definer's colour band along the bottom lies under F = 0 (the law's
  // value above f1), not on it.
  PlotAxes ax{{70, 84, kW - 100, kH - 164}, 0, 1, -law.c * 0.08, law.c * 1.1};
  // The definer's colour under the curve: the cue colour of the cursor and trajectory.
  for (int k = 0; k < 100; ++k) {
    const double d0 = k / 100.0;
    fig->FillRect({ax.X(d0), ax.area.y + ax.area.h - 7, ax.X(d0 + 0.01) - ax.X(d0) + 0.5, 6}, DefinerColor(d0 + 0.005));
  }
  fig->DrawAxes(ax, "boundary definer d [-] (0 dangerous, 1 safe)", "F(d) [N]", std::nullopt,
                NiceTicks(0, law.c * 1.1));
  std::vector<Point> curve;
  for (int k = 0; k <= 1000; ++k) {
    const double d = k / 1000.0;
    curve.push_back({ax.X(d), ax.Y(mech::FrictionMagnitude(law, d))});
  }
  const LineStyle line{kParallelSingularColor, 2.5};
  fig->Polyline(curve, line);
  TextStyle note;
  note.size = 10;
  note.h = Align::kCenter;
  for (double f : {law.f2, law.f1}) {
    fig->Polyline({{ax.X(f), ax.area.y}, {ax.X(f), ax.area.y + ax.area.h}}, {Color{0.5, 0.5, 0.5}, 1, 3});
  }
  fig->Text(ax.X(law.f2), ax.area.y - 14, "f2", note);
  fig->Text(ax.X(law.f1), ax.area.y - 14, "f1", note);
  fig->Legend(12, kH - 34,
              {{"F(d)", LegendItem::Kind::kLine, line},
               {"the definer's cue colour", LegendItem::Kind::kSwatch, {}, DefinerColor(0.3)}},
              2);
  return Finish(*fig, a.out, "friction");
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

// A square view [x0, x1] x [y0, y1] around the joints of every configuration, 15 % margin.
struct View {
  double cx = 0, cy = 0, side = 0;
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

// Fig. 6: the five-bar drawn in both assembly modes for the same actuated angles.
struct AssemblyArgs {
  std::string lengths = "0.1,0.12,0.12,0.16,0.16", dk = "1.9,1.2", out;
};
int PlotAssembly(const AssemblyArgs& a) {
  const mech::FiveBar fb = std::get<mech::FiveBar>(ParamsWithLengths(mech::MechanismKind::kFiveBar, a.lengths).linkage);
  const auto q = ParseDoubleList(a.dk, 2, "--dk");
  if (auto e = mech::Validate(fb))
    throw CLI::ValidationError("--lengths", scenes::FaultText(*e, engine::MechanismKind::kFiveBar));
  const auto up = mech::SolveDirect(fb, {q[0], q[1]}, 1), down = mech::SolveDirect(fb, {q[0], q[1]}, -1);
  if (!up || !down) {
    throw CLI::ValidationError("--dk", "the five-bar cannot assemble at theta1, theta2 = " + a.dk +
                                           " rad (|B1 B2| outside [|l3 - l4|, l3 + l4])");
  }
  CheckOut(a.out);
  auto fig = Open(a.out, kW, kH);
  Title(*fig, "The two assembly modes (paper Fig. 6)",
        "Five-bar, L0..L4 = " + Num(fb.l0) + ", " + Num(fb.l1) + ", " + Num(fb.l2) + ", " + Num(fb.l3) + ", " +
            Num(fb.l4) + " m, the same actuated angles \u03b81 = " + Num(q[0]) + ", \u03b82 = " + Num(q[1]) +
            " rad: two direct solutions, sign sin(\u03b84 \u2212 \u03b83) = +1 and \u22121");
  // A common square view around both configurations.
  const std::vector<mech::FiveBarConfig> configs{*up, *down};
  const View v = ViewAround(fb, configs);
  const double side = v.side, cx = v.cx, cy = v.cy;
  const double panel = std::min((kW - 150) / 2, kH - 150);
  for (int k = 0; k < 2; ++k) {
    const mech::FiveBarConfig& c = configs[static_cast<std::size_t>(k)];
    PlotAxes ax{{70 + k * (panel + 60), 90, panel, panel}, cx - side / 2, cx + side / 2, cy - side / 2, cy + side / 2};
    fig->DrawAxes(ax, "x [m]", "y [m]");
    DrawFiveBar(*fig, ax, fb, c, k == 0 ? kMouseColor : kStylusColor);
    TextStyle cap;
    cap.size = 12;
    cap.bold = true;
    cap.v = Align::kEnd;
    const double idx_a = mech::IndexA(c);
    fig->Text(ax.area.x, ax.area.y - 4,
              std::string("assembly mode ") + (k == 0 ? "+1" : "\u22121") + ", index_a = " + Num(idx_a), cap);
  }
  return Finish(*fig, a.out, "assembly");
}

// Fig. 5: the five-bar drawn in its four working modes, the four inverse solutions for the same P.
struct WorkingModesArgs {
  std::string lengths = "0.1,0.12,0.12,0.16,0.16", ik = "0.05,0.2", out;
};
int PlotWorkingModes(const WorkingModesArgs& a) {
  const mech::FiveBar fb = std::get<mech::FiveBar>(ParamsWithLengths(mech::MechanismKind::kFiveBar, a.lengths).linkage);
  const auto e = ParseDoubleList(a.ik, 2, "--ik");
  if (auto err = mech::Validate(fb))
    throw CLI::ValidationError("--lengths", scenes::FaultText(*err, engine::MechanismKind::kFiveBar));
  std::vector<mech::FiveBarConfig> configs;
  for (const mech::WorkingMode& m : mech::kWorkingModes) {
    const auto c = mech::SolveInverse(fb, {e[0], e[1]}, m);
    if (!c) {
      throw CLI::ValidationError("--ik", "P = " + a.ik +
                                             " m is out of reach of a leg (|A_i P| outside [|l_i - l_(i+2)|, "
                                             "l_i + l_(i+2)]): no four working modes there");
    }
    configs.push_back(*c);
  }
  CheckOut(a.out);
  constexpr double kPanel = 250, kGap = 70, kTop = 86;
  auto fig = Open(a.out, 70 + 2 * kPanel + kGap + 30, kTop + 2 * (kPanel + 66) + 10);
  Title(*fig, "The four working modes (paper Fig. 5)",
        "Five-bar, L0..L4 = " + Num(fb.l0) + ", " + Num(fb.l1) + ", " + Num(fb.l2) + ", " + Num(fb.l3) + ", " +
            Num(fb.l4) + " m, the same P = (" + Num(e[0]) + ", " + Num(e[1]) +
            ") m: four inverse solutions, (sign sin(\u03b83 \u2212 \u03b81), sign sin(\u03b84 \u2212 \u03b82))");
  const View v = ViewAround(fb, configs);
  for (std::size_t k = 0; k < configs.size(); ++k) {
    const mech::WorkingMode m = mech::kWorkingModes[k];
    const double x = 70 + static_cast<double>(k % 2) * (kPanel + kGap),
                 y = kTop + static_cast<double>(k / 2) * (kPanel + 66);
    PlotAxes ax{{x, y, kPanel, kPanel}, v.cx - v.side / 2, v.cx + v.side / 2, v.cy - v.side / 2, v.cy + v.side / 2};
    fig->DrawAxes(ax, "x [m]", "y [m]");
    DrawFiveBar(*fig, ax, fb, configs[k], AspectTint(k));
    TextStyle cap;
    cap.size = 12;
    cap.bold = true;
    cap.v = Align::kEnd;
    fig->Text(ax.area.x, ax.area.y - 4,
              std::string("working mode (") + (m.s1 > 0 ? "+" : "\u2212") + "," + (m.s2 > 0 ? "+" : "\u2212") +
                  "): index_a " + Num(mech::IndexA(configs[k])) + ", index_b " + Num(mech::IndexB(configs[k])),
              cap);
  }
  return Finish(*fig, a.out, "working-modes");
}

// Figs. 12 and 13: the case's scripted run (or a recorded trace) over the map of the mode E is in.
struct TrajectoryArgs {
  std::string scene, case_name, mechanism, behaviour, trace, out;
  int size = 300;
  bool without_mode_change = false;
};

int PlotTrajectory(const TrajectoryArgs& a) {
  CheckOut(a.out);
  if (a.size < 64 || a.size > 1024) {
    throw CLI::ValidationError("--size",
                               "expected 64 <= N <= 1024 cells per panel side, got " + std::to_string(a.size));
  }
  const std::optional<Scene> loaded = LoadSceneOrSay(a.scene);
  if (!loaded) return kExitBadInput;
  const Scene& scene = *loaded;
  RunOptions o = CaseRunOptions(a.case_name, a.mechanism, a.behaviour);
  const StudyCase* c = nullptr;
  if (a.case_name.empty()) {
    for (const StudyCase& k : scene.cases) {
      if (!o.mechanism || k.mechanism == *o.mechanism) {
        c = &k;
        break;
      }
    }
  } else {
    c = o.mechanism ? scene.FindCase(a.case_name, *o.mechanism) : scene.FindCase(a.case_name);
  }
  if (c == nullptr) {
    RunCase(scene, o);  // throws the runner's one line naming the flag and the cases
    return kExitBadInput;
  }
  o.case_name = c->name;
  o.mechanism = c->mechanism;
  std::vector<TrajectoryPath> paths;
  json runs = json::array();
  std::ostringstream sub;
  sub << SceneLabel(scene.path) << ", case " << c->name << (c->text.empty() ? "" : ": " + c->text);
  if (!a.trace.empty()) {
    std::string text;
    if (auto e = ReadInputFile(a.trace, "trace file", kMaxResultsFileBytes, &text)) {
      std::cerr << "kinhaptics: --trace: " << a.trace << ": " << *e << "\n";
      return kExitBadInput;
    }
    TrajectoryPath p;
    if (auto e = ReadTrajectoryTrace(text, &p)) {
      std::cerr << "kinhaptics: --trace: " << a.trace << ":" << *e << "\n";
      return kExitBadInput;
    }
    p.label = "E, the recorded trace";
    p.style = LineStyle{kInk, 2.0, 0, 0, kPaper};
    runs.push_back({{"source", "trace"}, {"samples", p.samples.size()}});
    paths.push_back(std::move(p));
  } else {
    RunSummary s;
    TrajectoryPath p = RunTrajectory(scene, o, &s);
    p.label = std::string("E") + (c->mode_change ? " with the mode change" : "") + " (" + s.behaviour +
              "): " + (s.reached ? "reached" : s.stop_reason);
    p.style = LineStyle{kInk, 2.0, 0, 0, kPaper};
    runs.push_back({{"source", "run"},
                    {"mode_change", c->mode_change.has_value()},
                    {"reached", s.reached},
                    {"stop_reason", s.stop_reason},
                    {"time_s", s.time_s},
                    {"mode_changes", s.mode_changes},
                    {"singularity_crossings", s.singularity_crossings},
                    {"samples", p.samples.size()}});
    sub << "; " << (s.reached ? "reached in " + Num(s.time_s) + " s" : "not reached: " + s.stop_reason);
    paths.push_back(std::move(p));
    if (a.without_mode_change && c->mode_change) {
      RunOptions o2 = o;
      o2.apply_mode_change = false;
      RunSummary s2;
      TrajectoryPath p2 = RunTrajectory(scene, o2, &s2);
      p2.label = std::string("E without the mode change: ") + (s2.reached ? "reached" : s2.stop_reason);
      p2.style = LineStyle{Color{0.0, 0.45, 0.70}, 2.0, 6, 4, kPaper};
      runs.push_back({{"source", "run"},
                      {"mode_change", false},
                      {"reached", s2.reached},
                      {"stop_reason", s2.stop_reason},
                      {"time_s", s2.time_s},
                      {"mode_changes", s2.mode_changes},
                      {"singularity_crossings", s2.singularity_crossings},
                      {"samples", p2.samples.size()}});
      sub << "; without the mode change " << (s2.reached ? "reached" : "not reached: " + s2.stop_reason);
      paths.push_back(std::move(p2));
    }
  }
  TrajectoryFigureOptions opt;
  opt.cells = a.size;
  static const char* const kModeKind[2] = {"posture", "working mode"};  // by mechanisms::Index
  opt.title = std::string(mech::DisplayName(c->mechanism)) + ": E's path over the map of the " +
              kModeKind[mech::Index(c->mechanism)] + " it is in";
  opt.subtitle = sub.str();
  opt.scene.study_case = c;
  TrajectoryFigureLayout layout;
  if (auto e = WriteTrajectoryFigure(scene.Setup(c->mechanism).params, paths, opt, a.out, &layout)) {
    std::cerr << "kinhaptics: " << *e << "\n";
    return kExitFailure;
  }
  json panels = json::array();
  for (const TrajectoryPanel& p : layout.panels) panels.push_back(p.mode);
  std::cout << json{{"figure", "trajectory"},
                    {"out", a.out},
                    {"format", FigureFormatName(*FigureFormatOf(a.out))},
                    {"width", layout.width},
                    {"height", layout.height},
                    {"case", c->name},
                    {"mechanism", mech::ToString(c->mechanism)},
                    {"panel_modes", panels},
                    {"runs", runs}}
                   .dump()
            << "\n";
  return kExitOk;
}

}  // namespace

void AddPlotVerb(CLI::App& app, VerbRun& run) {
  auto* cmd = app.add_subcommand(
      "plot", "Figures of the paper: joint-limit index, friction law, working and assembly modes, trajectories");
  cmd->require_subcommand(1);
  {
    auto* sub = cmd->add_subcommand("limit-index", "Fig. 3: the joint-limit index against the joint angle");
    auto args = std::make_shared<LimitArgs>();
    sub->add_option("--joint-limits", args->joint_limits, KeysHelp("MIN,MAX [rad]", LimitIndexKeys()))
        ->capture_default_str();
    sub->add_option("--margin", args->margin, "Margin w [rad] over which the index rises")->capture_default_str();
    sub->add_option("--out", args->out, "Output figure: .png, .svg or .pdf")->required();
    sub->callback([&run, args] { run = [args] { return PlotLimitIndex(*args); }; });
  }
  {
    auto* sub = cmd->add_subcommand("friction", "Fig. 11: the friction force F(d) against the boundary definer d");
    auto args = std::make_shared<FrictionArgs>();
    sub->add_option("--c", args->c, KeysHelp("Friction at and below f2 [N]", KeysOf(mech::ParamId::kFrictionC)))
        ->capture_default_str();
    sub->add_option("--f1", args->f1,
                    KeysHelp("Definer above which there is no friction [-]", KeysOf(mech::ParamId::kFrictionF1)))
        ->capture_default_str();
    sub->add_option("--f2", args->f2,
                    KeysHelp("Definer at and below which the friction is c [-]", KeysOf(mech::ParamId::kFrictionF2)))
        ->capture_default_str();
    sub->add_option("--out", args->out, "Output figure: .png, .svg or .pdf")->required();
    sub->callback([&run, args] { run = [args] { return PlotFriction(*args); }; });
  }
  {
    auto* sub =
        cmd->add_subcommand("assembly", "Fig. 6: the five-bar's two assembly modes for the same actuated angles");
    auto args = std::make_shared<AssemblyArgs>();
    AddLengthsFlag(sub, mech::MechanismKind::kFiveBar, args->lengths)->capture_default_str();
    sub->add_option("--dk", args->dk, "theta1,theta2 [rad]")->capture_default_str();
    sub->add_option("--out", args->out, "Output figure: .png, .svg or .pdf")->required();
    sub->callback([&run, args] { run = [args] { return PlotAssembly(*args); }; });
  }
  {
    auto* sub = cmd->add_subcommand("working-modes", "Fig. 5: the five-bar's four working modes for the same P");
    auto args = std::make_shared<WorkingModesArgs>();
    AddLengthsFlag(sub, mech::MechanismKind::kFiveBar, args->lengths)->capture_default_str();
    sub->add_option("--ik", args->ik, "P = x,y [m], reached in all four working modes")->capture_default_str();
    sub->add_option("--out", args->out, "Output figure: .png, .svg or .pdf")->required();
    sub->callback([&run, args] { run = [args] { return PlotWorkingModes(*args); }; });
  }
  {
    auto* sub = cmd->add_subcommand(
        "trajectory", "Figs. 12, 13: E's path of a study case over the map of the mode E is in at each point");
    auto args = std::make_shared<TrajectoryArgs>();
    sub->add_option("scene", args->scene, "Scene file (TOML), e.g. scenes/default.toml")->required();
    sub->add_option("--case", args->case_name, "Study case name (default: the first case)")
        ->check([](const std::string& t) {
          return t.empty() ? std::string("expected a case name, got ''") : std::string();
        });
    sub->add_option("--mechanism", args->mechanism, "serial | fivebar (picks the case of that mechanism)")
        ->check(CLI::IsMember({"serial", "fivebar"}));
    sub->add_option("--behaviour", args->behaviour,
                    KeysHelp("kinematic | dynamic (default: the scene's)", KeysOf(mech::ParamId::kBehaviour)))
        ->check([](const std::string& t) { return CheckChoiceFlag(KeysOf(mech::ParamId::kBehaviour)[0], t); });
    sub->add_option("--trace", args->trace, "Draw this `run --trace` CSV instead of running the case")
        ->check([](const std::string& t) {
          return t.empty() ? std::string("expected a file path, got ''") : std::string();
        });
    sub->add_flag("--without-mode-change", args->without_mode_change,
                  "Also run the case without its mode change and mark where E stops (Fig. 13)");
    sub->add_option("--size", args->size, "Map cells per panel side (64..1024), one pixel (PNG) or point each")
        ->capture_default_str();
    sub->add_option("--out", args->out, "Output figure: .png, .svg or .pdf")->required();
    sub->callback([&run, args] { run = [args] { return PlotTrajectory(*args); }; });
  }
}

}  // namespace kinhaptics::cli
