// `kinhaptics compare SCENE [--case NAME] [--mechanism serial|fivebar] [--timeout S] [--json FILE|-]
//  [--plot FILE.png|svg|pdf]`:
// one case in both behaviours with the same scripted hand, and the figures that tell them apart.
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "cli_params.h"
#include "cli_verbs.h"
#include "kinhaptics/figures/compare_plot.h"
#include "kinhaptics/figures/figure.h"
#include "kinhaptics/scenes/compare.h"
#include "kinhaptics/scenes/scene.h"
#include "output_paths.h"

namespace kinhaptics::cli {
using figures::CheckFigurePath;
using figures::WriteCompareFigure;
using scenes::CompareCase;
using scenes::CompareJson;
using scenes::CompareResult;
using scenes::PrintCompare;
using scenes::RunOptions;
using scenes::Scene;
using scenes::StudyCase;
namespace {

struct CompareArgs {
  std::string scene, case_name, mechanism, json, plot;
  double timeout = 0;
  bool force = false;
};

int RunCompare(const CompareArgs& a) {
  if (auto e = CheckPathUses({{"scene", a.scene, PathUse::kInput},
                              {"--json", a.json, PathUse::kOutput},
                              {"--plot", a.plot, PathUse::kOutput}},
                             a.force)) {
    std::cerr << "kinhaptics: " << *e << "\n";
    return kExitBadInput;
  }
  const std::optional<Scene> loaded = LoadSceneOrSay(a.scene);
  if (!loaded) return kExitBadInput;
  const Scene& scene = *loaded;
  RunOptions o = CaseRunOptions(a.case_name, a.mechanism, "");
  if (a.timeout > 0) o.timeout = a.timeout;
  const CompareResult r = CompareCase(scene, o);
  if (!a.plot.empty()) {
    const StudyCase* c = o.mechanism ? scene.FindCase(r.kinematic.run.case_name, *o.mechanism)
                                     : scene.FindCase(r.kinematic.run.case_name);
    if (c == nullptr) c = &scene.cases.front();  // CompareCase found it: the first case of the scene
    if (auto e = WriteCompareFigure(scene, *c, r, a.plot)) {
      std::cerr << "kinhaptics: --plot: " << *e << "\n";
      return kExitFailure;
    }
  }
  if (a.json.empty()) {
    PrintCompare(std::cout, r);
  } else if (a.json == "-") {
    std::cout << CompareJson(r) << "\n";
  } else {
    std::ofstream js(a.json, std::ios::trunc);
    js << CompareJson(r) << "\n";
    js.close();
    if (!js) {
      std::cerr << "kinhaptics: --json: cannot write " << a.json << "\n";
      return kExitFailure;
    }
    PrintCompare(std::cout, r);
  }
  std::cout << std::flush;
  if (!std::cout) {
    std::cerr << "kinhaptics: compare: writing to stdout failed\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

void AddCompareVerb(CLI::App& app, VerbRun& run) {
  auto* cmd = app.add_subcommand(
      "compare", "Run a study case kinematic and dynamic with the same scripted hand and print what differs");
  auto a = std::make_shared<CompareArgs>();
  cmd->add_option("scene", a->scene, "Scene file (TOML), e.g. scenes/lesson_fivebar_dynamic.toml")->required();
  cmd->add_option("--case", a->case_name, "Study case name (default: the first case)")->check(NameCheck);
  cmd->add_option("--mechanism", a->mechanism, "serial | fivebar (picks the case of that mechanism)")
      ->check(CLI::IsMember({"serial", "fivebar"}));
  cmd->add_option("--json", a->json, "Write the figures as JSON to this file, or - for stdout (instead of the table)")
      ->check(PathCheck);
  cmd->add_option("--plot", a->plot, "Draw both paths over the map, lag and force against time (.png, .svg, .pdf)")
      ->check([](const std::string& text) { return CheckFigurePath(text).value_or(""); });
  cmd->add_option("--timeout", a->timeout, "Give up after this simulated time [s] (default: the case's)")
      ->check(SecondsCheck);
  cmd->add_flag("--force", a->force, "Let --json or --plot replace an existing results file");
  cmd->callback([&run, a] { run = [a] { return RunCompare(*a); }; });
}

}  // namespace kinhaptics::cli
