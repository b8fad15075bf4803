#pragma once
// Private to cli/: each verb adds its subcommand to the app and, when chosen, sets `run`.
#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>

#include "flag_checks.h"
#include "kinhaptics/cli/cli.h"

namespace kinhaptics::scenes {
struct Scene;  // kinhaptics/scenes/scene.h: not included here, the fuzz targets that use this header build without
               // Eigen
}

namespace kinhaptics::cli {

using VerbRun = std::function<int()>;

void AddKinematicsVerb(CLI::App& app, VerbRun& run);         // cli_kinematics.cpp
void AddMapVerb(CLI::App& app, VerbRun& run);                // cli_map.cpp
void AddRunVerb(CLI::App& app, VerbRun& run);                // cli_run.cpp
void AddReportVerb(CLI::App& app, VerbRun& run);             // cli_report.cpp
void AddCompareVerb(CLI::App& app, VerbRun& run);            // cli_compare.cpp
void AddPlotVerb(CLI::App& app, VerbRun& run);               // cli_plot.cpp
void AddCheckVerb(CLI::App& app, VerbRun& run);              // cli_check.cpp
void AddGuiVerb(CLI::App& app, VerbRun& run, GuiEntry gui);  // cli.cpp

/// The scene at path, or its error's one line on stderr and nullopt (the verb then exits kExitBadInput).
std::optional<scenes::Scene> LoadSceneOrSay(const std::string& path);  // cli.cpp

/// Splits "a,b,c" into exactly n finite doubles; throws CLI::ValidationError naming the flag otherwise.
std::vector<double> ParseDoubleList(const std::string& text, std::size_t n, const std::string& flag);

}  // namespace kinhaptics::cli
