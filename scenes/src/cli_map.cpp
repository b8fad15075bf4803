// Placeholder until the map verb lands (being built in this session); it refuses to run.
#include "cli_verbs.h"
#include <iostream>
namespace kinhaptics::scenes {
void AddMapVerb(CLI::App& app, VerbRun& run) {
  app.add_subcommand("map", "(not built yet)")->callback([&run] {
    run = [] { std::cerr << "kinhaptics: the map verb is not built yet\n"; return kExitFailure; };
  });
}
}  // namespace kinhaptics::scenes
