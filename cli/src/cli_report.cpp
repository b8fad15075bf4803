// `kinhaptics report RESULTS.csv... [--participant P]... [--since DATE] [--format text|csv|json]
// [--plot FILE.(png|svg|pdf)]`: the evaluation of one or several results files (a class, one per machine).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <set>

#include "cli_verbs.h"
#include "kinhaptics/evaluation/report.h"
#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/figures/figure.h"
#include "kinhaptics/figures/report_plot.h"
#include "output_paths.h"

namespace kinhaptics::cli {
using evaluation::ComputeReport;
using evaluation::FormatReport;
using evaluation::FormatReportCsv;
using evaluation::FormatReportJson;
using evaluation::ReadResults;
using evaluation::Report;
using evaluation::ResultsFile;
using evaluation::TrialResult;
using figures::CheckFigurePath;
using figures::WriteReportPlot;
namespace {

struct ReportArgs {
  std::vector<std::string> results, participants;
  std::string plot, since, format = "text";
  bool force = false;
};

int RunReport(const ReportArgs& a) {
  std::vector<PathUse> uses;
  for (const std::string& path : a.results) uses.push_back({"results file " + path, path, PathUse::kInput});
  uses.push_back({"--plot", a.plot, PathUse::kOutput});
  if (auto e = CheckPathUses(uses, a.force)) {
    std::cerr << "kinhaptics: " << *e << "\n";
    return kExitBadInput;
  }
  std::vector<TrialResult> rows;
  std::set<std::string> seen;
  for (const std::string& path : a.results) {
    std::error_code ec;
    const std::string canonical = std::filesystem::weakly_canonical(path, ec).string();
    if (!seen.insert(ec ? path : canonical).second) {
      std::cerr << "kinhaptics: " << path << ": results file given twice (its trials would count twice)\n";
      return kExitBadInput;
    }
    ResultsFile file;
    if (auto e = ReadResults(path, &file)) {
      std::cerr << "kinhaptics: " << *e << "\n";
      return kExitBadInput;
    }
    for (const auto& p : file.problems) std::cerr << "kinhaptics: " << p << "\n";
    for (const auto& n : file.notes) std::cerr << "kinhaptics: " << n << "\n";
    for (auto& r : file.rows) rows.push_back(std::move(r));
  }
  // Filters: participants (any of those given) and trials at or after --since (ISO 8601 strings compare in
  // time order; a date alone means its midnight UTC).
  const std::size_t before = rows.size();
  std::erase_if(rows, [&](const TrialResult& r) {
    if (!a.participants.empty() &&
        std::find(a.participants.begin(), a.participants.end(), r.participant) == a.participants.end()) {
      return true;
    }
    return !a.since.empty() && r.timestamp < a.since;
  });
  if (rows.size() != before && a.format == "text") {
    std::cout << "filter: " << rows.size() << " of " << before << " trials kept\n\n";
  }
  const Report report = ComputeReport(rows);
  if (a.format == "csv") {
    std::cout << FormatReportCsv(report);
  } else if (a.format == "json") {
    std::cout << FormatReportJson(report);
  } else {
    std::cout << FormatReport(report);
  }
  if (!a.plot.empty()) {
    std::vector<std::string> pages;
    if (auto e = WriteReportPlot(report, rows, a.plot, &pages)) {
      std::cerr << "kinhaptics: " << *e << "\n";
      return kExitFailure;
    }
    if (pages.size() > 1) {
      std::cerr << "kinhaptics: the plot has " << pages.size() << " pages: " << pages.front() << " .. " << pages.back()
                << "\n";
    }
  }
  return kExitOk;
}

}  // namespace

void AddReportVerb(CLI::App& app, VerbRun& run) {
  auto* cmd =
      app.add_subcommand("report", "Evaluation of results files: per case, behaviour and condition, with rank tests");
  auto args = std::make_shared<ReportArgs>();
  cmd->add_option("results", args->results, "Results CSVs written by `run --results` or the GUI (one or more)")
      ->required();
  cmd->add_option("--participant", args->participants, "Only these participants' trials (repeatable)");
  cmd->add_option("--since", args->since, "Only trials at or after this UTC date or time (YYYY-MM-DD[THH:MM:SSZ])")
      ->check(SinceCheck);
  cmd->add_option("--format", args->format, "text (tables), csv or json (the numbers alone)")
      ->check([](const std::string& s) {
        return s == "text" || s == "csv" || s == "json" ? std::string() : "expected text, csv or json, got '" + s + "'";
      });
  cmd->add_option("--plot", args->plot, "Also draw the times per case and condition (.png, .svg or .pdf)")
      ->check([](const std::string& text) {
        if (text.empty()) return std::string("expected a file path, got ''");
        return CheckFigurePath(text).value_or("");
      });
  cmd->add_flag("--force", args->force, "Let --plot replace an existing results file");
  cmd->callback([&run, args] { run = [args] { return RunReport(*args); }; });
}

}  // namespace kinhaptics::cli
