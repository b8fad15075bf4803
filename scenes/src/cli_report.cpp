// Placeholder until the report verb lands (being built in this session); it refuses to run.
#include "cli_verbs.h"
#include <iostream>
namespace kinhaptics::scenes {
void AddReportVerb(CLI::App& app, VerbRun& run) {
  app.add_subcommand("report", "(not built yet)")->callback([&run] {
    run = [] { std::cerr << "kinhaptics: the report verb is not built yet\n"; return kExitFailure; };
  });
}
}  // namespace kinhaptics::scenes
