// `kinhaptics report RESULTS.csv [--plot FILE.png]`: tables per case and device, mouse against stylus.
#include <iostream>

#include "cli_verbs.h"
#include "kinhaptics/scenes/report.h"
#include "kinhaptics/scenes/results.h"

namespace kinhaptics::scenes {
namespace {

struct ReportArgs {
  std::string results, plot;
};

int RunReport(const ReportArgs& a) {
  ResultsFile file;
  if (auto e = ReadResults(a.results, &file)) {
    std::cerr << "kinhaptics: " << *e << "\n";
    return kExitBadInput;
  }
  for (const auto& p : file.problems) std::cerr << "kinhaptics: " << p << "\n";
  const Report report = ComputeReport(file.rows);
  std::cout << FormatReport(report);
  if (!a.plot.empty()) {
    if (auto e = WriteReportPlot(file.rows, a.plot)) {
      std::cerr << "kinhaptics: " << *e << "\n";
      return kExitFailure;
    }
  }
  return kExitOk;
}

}  // namespace

void AddReportVerb(CLI::App& app, VerbRun& run) {
  auto* cmd = app.add_subcommand("report", "Statistics of a results CSV: per case and device, mouse vs stylus");
  auto args = std::make_shared<ReportArgs>();
  cmd->add_option("results", args->results, "Results CSV written by `run --results` or the GUI")->required();
  cmd->add_option("--plot", args->plot, "Also draw the times per device and case to this PNG")
      ->check([](const std::string& text) { return text.empty() ? std::string("expected a file path, got ''") : std::string(); });
  cmd->callback([&run, args] { run = [args] { return RunReport(*args); }; });
}

}  // namespace kinhaptics::scenes
