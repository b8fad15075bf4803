// Placeholder until the run verb lands (being built in this session); it refuses to run.
#include "cli_verbs.h"
#include <iostream>
namespace kinhaptics::scenes {
void AddRunVerb(CLI::App& app, VerbRun& run) {
  app.add_subcommand("run", "(not built yet)")->callback([&run] {
    run = [] { std::cerr << "kinhaptics: the run verb is not built yet\n"; return kExitFailure; };
  });
}
}  // namespace kinhaptics::scenes
