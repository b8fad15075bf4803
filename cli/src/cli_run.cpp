// `kinhaptics run SCENE [--case NAME] [--mechanism serial|fivebar] [--device scripted] [--behaviour ...]
//  [--trace FILE.csv] [--json FILE|-] [--results FILE.csv] [--quiet] [--participant LABEL] [--timeout S]`.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "cli_params.h"
#include "cli_verbs.h"
#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/scenes/runner.h"
#include "kinhaptics/scenes/scene.h"
#include "output_paths.h"

namespace kinhaptics::cli {
using evaluation::AppendResult;
using evaluation::CheckResultsFile;
using scenes::kMaxRunTimeout;
using scenes::kMaxTraceBytes;
using scenes::RunCase;
using scenes::RunOptions;
using scenes::RunSummary;
using scenes::Scene;
using scenes::SummaryJson;
using scenes::ToTrialResult;
static_assert(kMaxFlagSeconds == kMaxRunTimeout, "the time-out flags take what the runner does");
namespace {

struct RunArgs {
  std::string scene, case_name, mechanism, device = "scripted", behaviour, trace, json, results, participant;
  double timeout = 0;
  int trace_every = 1;
  std::uint64_t trace_max_mb = kMaxTraceBytes >> 20;
  bool quiet = false, no_feedback = false, no_mode_change = false, force = false;
};

int RunRun(const RunArgs& a) {
  if (auto e = CheckPathUses({{"scene", a.scene, PathUse::kInput},
                              {"--trace", a.trace, PathUse::kOutput},
                              {"--json", a.json, PathUse::kOutput},
                              {"--results", a.results, PathUse::kAppend}},
                             a.force)) {
    std::cerr << "kinhaptics: " << *e << "\n";
    return kExitBadInput;
  }
  const std::optional<Scene> loaded = LoadSceneOrSay(a.scene);
  if (!loaded) return kExitBadInput;
  const Scene& scene = *loaded;
  // Before the run, not after it: a trial that cannot be recorded is not run (a FIFO, a foreign CSV).
  if (!a.results.empty()) {
    if (auto e = CheckResultsFile(a.results)) {
      std::cerr << "kinhaptics: --results: " << *e << "\n";
      return kExitBadInput;
    }
  }
  RunOptions o = CaseRunOptions(a.case_name, a.mechanism, a.behaviour);
  o.device = a.device;
  o.force_feedback = !a.no_feedback;
  o.apply_mode_change = !a.no_mode_change;
  if (a.timeout > 0) o.timeout = a.timeout;
  std::ofstream trace;
  if (!a.trace.empty()) {
    trace.open(a.trace, std::ios::binary | std::ios::trunc);
    if (!trace) {
      // A failure of the file system, as for --json and --results: exit 1 (2 is for a malformed input).
      std::cerr << "kinhaptics: --trace: cannot write " << a.trace << ": " << std::strerror(errno) << "\n";
      return kExitFailure;
    }
    o.trace = &trace;
    o.trace_every = a.trace_every;
    o.trace_max_bytes = a.trace_max_mb << 20;
  }
  if (!a.quiet) o.progress = &std::cerr;
  const RunSummary s = RunCase(scene, o);
  // The trial's row first: a trace or summary that cannot be written (a full disk) loses no recorded trial.
  std::optional<std::string> results_error;
  if (!a.results.empty()) results_error = AppendResult(a.results, ToTrialResult(s, a.participant, o.force_feedback));
  if (results_error) std::cerr << "kinhaptics: " << *results_error << "\n";
  if (trace.is_open()) {
    errno = 0;
    trace.close();
    if (!trace) {
      const int err = errno;
      std::cerr << "kinhaptics: --trace: writing " << a.trace
                << " failed: " << (err != 0 ? std::strerror(err) : "the stream reported an error") << "\n";
      return kExitFailure;
    }
    if (s.trace_capped) {
      std::cerr << "kinhaptics: --trace: " << a.trace << " stopped at the " << a.trace_max_mb
                << " MiB cap (--trace-max-mb) after " << s.trace_rows
                << " rows; the run went on to its end (--trace-every N keeps one row in N)\n";
    }
  }
  if (!a.json.empty()) {
    if (a.json == "-") {
      std::cout << SummaryJson(s) << "\n" << std::flush;
      if (!std::cout) {
        std::cerr << "kinhaptics: --json: writing the summary to stdout failed\n";
        return kExitFailure;
      }
    } else {
      const std::string text = SummaryJson(s) + "\n";
      std::FILE* f = std::fopen(a.json.c_str(), "wb");
      int err = errno;
      bool ok = f != nullptr && std::fwrite(text.data(), 1, text.size(), f) == text.size();
      if (f != nullptr) {
        err = errno;
        const bool closed = std::fclose(f) == 0;  // a full disk may only show here, when the buffer is flushed
        if (ok && !closed) err = errno;
        ok = ok && closed;
      }
      if (!ok) {
        std::cerr << "kinhaptics: --json: cannot write " << a.json << ": " << std::strerror(err) << "\n";
        return kExitFailure;
      }
    }
  }
  if (results_error) return kExitFailure;
  if (a.json.empty() && !a.quiet) {
    std::cout << s.mechanism << "/" << s.case_name << " (" << s.behaviour
              << "): " << (s.reached ? "reached" : "not reached (" + s.stop_reason + ")") << " in " << s.time_s
              << " s, index " << s.index_min << ".." << s.index_max << ", path " << s.path_length_m << " m, max force "
              << s.force_max_n << " N\n";
  }
  return kExitOk;
}

}  // namespace

void AddRunVerb(CLI::App& app, VerbRun& run) {
  auto* cmd = app.add_subcommand("run", "Run a study case headless with the scripted hand, in simulated time");
  auto a = std::make_shared<RunArgs>();
  cmd->add_option("scene", a->scene, "Scene file (TOML), e.g. scenes/default.toml")->required();
  cmd->add_option("--case", a->case_name, "Study case name (default: the first case)")->check(NameCheck);
  cmd->add_option("--mechanism", a->mechanism, "serial | fivebar (picks the case of that mechanism)")
      ->check(CLI::IsMember({"serial", "fivebar"}));
  cmd->add_option("--device", a->device, "Input device; headless: scripted")->check(CLI::IsMember({"scripted"}));
  cmd->add_option("--behaviour", a->behaviour,
                  KeysHelp("kinematic | dynamic (default: the scene's)", KeysOf(mechanisms::ParamId::kBehaviour)))
      ->check(
          [](const std::string& text) { return CheckChoiceFlag(KeysOf(mechanisms::ParamId::kBehaviour)[0], text); });
  // An empty path is a typo (an unset shell variable), not "no file": refused like any malformed value.
  cmd->add_option("--trace", a->trace, "Write one CSV row per tick to this file")->check(PathCheck);
  cmd->add_option("--trace-every", a->trace_every, "Write one trace row every N ticks (default 1)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--trace-max-mb", a->trace_max_mb, "Stop the trace before this size [MiB] (default 1024)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1} << 20));
  cmd->add_option("--json", a->json, "Write the JSON summary to this file, or - for stdout")->check(PathCheck);
  cmd->add_option("--results", a->results, "Append the trial to this results CSV (fsync'ed)")->check(PathCheck);
  cmd->add_option("--participant", a->participant, "Participant or session label for --results");
  cmd->add_option("--timeout", a->timeout, "Give up after this simulated time [s] (default: the case's)")
      ->check(SecondsCheck);
  cmd->add_flag("--force", a->force, "Let --trace or --json replace an existing results file");
  cmd->add_flag("--quiet", a->quiet, "No progress line, no summary line");
  cmd->add_flag("--no-feedback", a->no_feedback, "Force feedback off (cues computed, zero force sent)");
  cmd->add_flag("--no-mode-change", a->no_mode_change, "Ignore the case's mode change (shows why it is needed)");
  cmd->callback([&run, a] { run = [a] { return RunRun(*a); }; });
}

}  // namespace kinhaptics::cli
