// `kinhaptics check SCENE [--case NAME] [--mechanism serial|fivebar]`: proves or refutes each study case's
// claim (scenes/lesson_check.h), one line per case on stdout; exit 1 when a claim does not hold.
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli_verbs.h"
#include "kinhaptics/scenes/lesson_check.h"
#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::cli {
using scenes::CaseCheck;
using scenes::CheckCases;
using scenes::Scene;
using scenes::StudyCase;
namespace {

struct CheckArgs {
  std::string scene, case_name, mechanism;
};

int RunCheck(const CheckArgs& a) {
  const std::optional<Scene> loaded = LoadSceneOrSay(a.scene);
  if (!loaded) return kExitBadInput;
  const Scene& scene = *loaded;
  std::vector<const StudyCase*> cases;
  for (const StudyCase& c : scene.cases) {
    if (!a.case_name.empty() && c.name != a.case_name) continue;
    if (!a.mechanism.empty() && engine::ToString(c.mechanism) != a.mechanism) continue;
    cases.push_back(&c);
  }
  if (cases.empty()) {
    std::string names;
    for (const auto& k : scene.cases)
      names += (names.empty() ? "" : ", ") + std::string(engine::ToString(k.mechanism)) + "/" + k.name;
    std::cerr << "kinhaptics: --case: no case named '" << a.case_name << "'"
              << (a.mechanism.empty() ? "" : " for the " + a.mechanism) << " in " << a.scene << " (cases: " << names
              << ")\n";
    return kExitBadInput;
  }
  bool all = true;
  for (const CaseCheck& r : CheckCases(scene, cases)) {
    std::cout << ToString(r) << "\n";
    all = all && r.holds;
  }
  std::cout << std::flush;
  if (!std::cout) {
    std::cerr << "kinhaptics: check: writing to stdout failed\n";
    return kExitFailure;
  }
  return all ? kExitOk : kExitFailure;
}

}  // namespace

void AddCheckVerb(CLI::App& app, VerbRun& run) {
  auto* cmd = app.add_subcommand("check", "Prove or refute each study case's claim (smooth, close, mode_change)");
  auto args = std::make_shared<CheckArgs>();
  cmd->add_option("scene", args->scene, "Scene file (TOML)")->required();
  cmd->add_option("--case", args->case_name, "Only the case(s) of this name")->check(NameCheck);
  cmd->add_option("--mechanism", args->mechanism, "Only the cases of this mechanism")
      ->check(CLI::IsMember({"serial", "fivebar"}));
  cmd->callback([&run, args] { run = [args] { return RunCheck(*args); }; });
}

}  // namespace kinhaptics::cli
