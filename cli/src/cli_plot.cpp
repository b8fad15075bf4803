// `kinhaptics plot (limit-index|friction|working-modes|assembly|trajectory) ... --out FILE.(png|svg|pdf)`: the
// flags of the paper's figures drawn in figures/ (paper_plot.h: Figs. 3, 11, 5 and 6; trajectory_plot.h: Figs.
// 12 and 13), read through the parameter table, and a JSON summary on stdout.
#include <initializer_list>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string_view>
#include <utility>
#include <vector>

#include "cli_params.h"
#include "cli_verbs.h"
#include "kinhaptics/figures/figure.h"
#include "kinhaptics/figures/paper_plot.h"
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
using figures::AssemblyPlot;
using figures::CaseTrajectoryFigure;
using figures::CaseTrajectoryPlot;
using figures::CaseTrajectoryRun;
using figures::CheckFigurePath;
using figures::CheckTrajectoryCells;
using figures::FigureFormatName;
using figures::FigureFormatOf;
using figures::FigureSize;
using figures::FrictionPlot;
using figures::LimitIndexPlot;
using figures::PlotArgFault;
using figures::ReadTrajectoryTrace;
using figures::TrajectoryPanel;
using figures::TrajectoryPath;
using figures::WorkingModesPlot;
using figures::WriteAssemblyFigure;
using figures::WriteCaseTrajectoryFigure;
using figures::WriteFrictionFigure;
using figures::WriteLimitIndexFigure;
using figures::WriteWorkingModesFigure;
using scenes::RunCase;
using scenes::RunOptions;
using scenes::Scene;
using scenes::StudyCase;
using text::kMaxResultsFileBytes;
using text::ReadInputFile;
namespace {

namespace mech = kinhaptics::mechanisms;
using nlohmann::json;

void CheckOut(const std::string& out) {
  if (auto e = CheckFigurePath(out)) throw CLI::ValidationError("--out", *e);
}

// A figure's argument fault said after the flag that set the field (flag_of_field: field, flag); a field no
// flag sets is said by its own name.
void SayFault(const std::optional<PlotArgFault>& fault,
              std::initializer_list<std::pair<std::string_view, const char*>> flag_of_field) {
  if (!fault) return;
  for (const auto& [field, flag] : flag_of_field) {
    if (fault->field == field) throw CLI::ValidationError(flag, fault->what);
  }
  throw std::invalid_argument(ToString(*fault));
}

// The figure's summary on stdout, or its write error on stderr.
int Written(const std::optional<std::string>& error, const char* what, const std::string& out, const FigureSize& size) {
  if (error) {
    std::cerr << "kinhaptics: " << *error << "\n";
    return kExitFailure;
  }
  std::cout << json{{"figure", what},
                    {"out", out},
                    {"format", FigureFormatName(*FigureFormatOf(out))},
                    {"width", size.width},
                    {"height", size.height}}
                   .dump()
            << "\n";
  return kExitOk;
}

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
  const LimitIndexPlot plot{mech::Limits(params.linkage)[0], a.margin};
  // The range, said as the serial arm's validator says it (`map serial --joint-limits 1,0`).
  if (auto e = mech::ValidateJointLimit(plot.stops)) {
    throw std::invalid_argument(std::string(LimitIndexKeys()[0]) + " " + *e);
  }
  SayFault(Check(plot), {{"margin", "--margin"}});
  CheckOut(a.out);
  FigureSize size;
  return Written(WriteLimitIndexFigure(plot, a.out, &size), "limit-index", a.out, size);
}

struct FrictionArgs {
  std::string c = "1.5", f1 = "0.5", f2 = "0.1", out;
};
int PlotFriction(const FrictionArgs& a) {
  engine::SimulationParams params;
  SetRowsFromFlag("--c", KeysOf(mech::ParamId::kFrictionC), a.c, params);
  SetRowsFromFlag("--f1", KeysOf(mech::ParamId::kFrictionF1), a.f1, params);
  SetRowsFromFlag("--f2", KeysOf(mech::ParamId::kFrictionF2), a.f2, params);
  const FrictionPlot plot{params.friction};
  if (auto e = mech::Validate(plot.law)) {
    throw CLI::ValidationError("--c/--f1/--f2", scenes::FaultText(*e, engine::MechanismKind::kSerial));
  }
  CheckOut(a.out);
  FigureSize size;
  return Written(WriteFrictionFigure(plot, a.out, &size), "friction", a.out, size);
}

mech::FiveBar FiveBarOf(const std::string& lengths) {
  return std::get<mech::FiveBar>(ParamsWithLengths(mech::MechanismKind::kFiveBar, lengths).linkage);
}
// The five-bar's fault said with the table's keys.
void CheckFiveBar(const mech::FiveBar& fb) {
  if (auto e = mech::Validate(fb)) {
    throw CLI::ValidationError("--lengths", scenes::FaultText(*e, engine::MechanismKind::kFiveBar));
  }
}

struct AssemblyArgs {
  std::string lengths = "0.1,0.12,0.12,0.16,0.16", dk = "1.9,1.2", out;
};
int PlotAssembly(const AssemblyArgs& a) {
  const mech::FiveBar fb = FiveBarOf(a.lengths);
  const auto q = ParseDoubleList(a.dk, 2, "--dk");
  CheckFiveBar(fb);
  const AssemblyPlot plot{fb, {q[0], q[1]}};
  SayFault(Check(plot), {{"theta", "--dk"}});
  CheckOut(a.out);
  FigureSize size;
  return Written(WriteAssemblyFigure(plot, a.out, &size), "assembly", a.out, size);
}

struct WorkingModesArgs {
  std::string lengths = "0.1,0.12,0.12,0.16,0.16", ik = "0.05,0.2", out;
};
int PlotWorkingModes(const WorkingModesArgs& a) {
  const mech::FiveBar fb = FiveBarOf(a.lengths);
  const auto p = ParseDoubleList(a.ik, 2, "--ik");
  CheckFiveBar(fb);
  const WorkingModesPlot plot{fb, {p[0], p[1]}};
  SayFault(Check(plot), {{"p_W", "--ik"}});
  CheckOut(a.out);
  FigureSize size;
  return Written(WriteWorkingModesFigure(plot, a.out, &size), "working-modes", a.out, size);
}

// Figs. 12 and 13: the case's scripted run (or a recorded trace) over the map of the mode E is in.
struct TrajectoryArgs {
  std::string scene, case_name, mechanism, behaviour, trace, out;
  int size = 300;
  bool without_mode_change = false;
};

// One run's line of the summary.
json RunJson(const CaseTrajectoryRun& r) {
  if (r.from_trace) return {{"source", "trace"}, {"samples", r.samples}};
  return {{"source", "run"},
          {"mode_change", r.mode_change},
          {"reached", r.summary.reached},
          {"stop_reason", r.summary.stop_reason},
          {"time_s", r.summary.time_s},
          {"mode_changes", r.summary.mode_changes},
          {"singularity_crossings", r.summary.singularity_crossings},
          {"samples", r.samples}};
}

int PlotTrajectory(const TrajectoryArgs& a) {
  CheckOut(a.out);
  SayFault(CheckTrajectoryCells(a.size), {{"cells", "--size"}});
  const std::optional<Scene> loaded = LoadSceneOrSay(a.scene);
  if (!loaded) return kExitBadInput;
  const Scene& scene = *loaded;
  CaseTrajectoryPlot plot;
  plot.run = CaseRunOptions(a.case_name, a.mechanism, a.behaviour);
  const RunOptions& o = plot.run;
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
  plot.scene = &scene;
  plot.study_case = c;
  plot.without_mode_change = a.without_mode_change;
  plot.cells = a.size;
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
    plot.trace = std::move(p);
  }
  CaseTrajectoryFigure figure;
  if (auto e = WriteCaseTrajectoryFigure(plot, a.out, &figure)) {
    std::cerr << "kinhaptics: " << *e << "\n";
    return kExitFailure;
  }
  json panels = json::array(), runs = json::array();
  for (const TrajectoryPanel& p : figure.layout.panels) panels.push_back(p.mode);
  for (const CaseTrajectoryRun& r : figure.runs) runs.push_back(RunJson(r));
  std::cout << json{{"figure", "trajectory"},
                    {"out", a.out},
                    {"format", FigureFormatName(*FigureFormatOf(a.out))},
                    {"width", figure.layout.width},
                    {"height", figure.layout.height},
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
