#include "kinhaptics/cli/cli.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <utility>
#include <variant>

#include "cli_verbs.h"
#include "flag_checks.h"
#include "kinhaptics/haptics/exit_guard.h"
#include "kinhaptics/scenes/scene.h"
#include "output_paths.h"

namespace kinhaptics::cli {
using scenes::LoadScene;
using scenes::ParseError;
using scenes::Scene;
using scenes::SceneResult;

std::optional<Scene> LoadSceneOrSay(const std::string& path) {
  SceneResult loaded = LoadScene(path);
  if (auto* e = std::get_if<ParseError>(&loaded)) {
    std::cerr << e->ToString() << "\n";
    return std::nullopt;
  }
  return std::get<Scene>(std::move(loaded));
}

std::string DefaultGuiResultsPath() {
  const char* data = std::getenv("XDG_DATA_HOME");
  if (data != nullptr && data[0] == '/') return std::string(data) + "/kinhaptics/results.csv";
  const char* home = std::getenv("HOME");
  if (home != nullptr && home[0] == '/') return std::string(home) + "/.local/share/kinhaptics/results.csv";
  return {};
}

// The per-user data folder, made when the GUI starts (the results file itself when the first trial ends).
void MakeDataFolder(const std::string& results) {
  std::error_code ec;
  if (!results.empty()) std::filesystem::create_directories(std::filesystem::path(results).parent_path(), ec);
}

void AddGuiVerb(CLI::App& app, VerbRun& run, GuiEntry gui) {
  auto* cmd = app.add_subcommand("gui", "Open the interactive application (serial arm left, five-bar right)");
  auto opts = std::make_shared<GuiOptions>();
  cmd->add_option("scene", opts->scene, "Scene file (TOML); default: the default scene");
  // An empty path is a typo (an unset shell variable), not "no file": refused like any malformed value.
  cmd->add_option("--screenshot", opts->screenshot, "Render, save the last frame to this PNG (.png) and exit")
      ->check(ScreenshotCheck);
  // A frame of the software renderer takes up to ~50 ms at 1600x900: 1000 frames is under a minute.
  cmd->add_option("--frames", opts->frames, "Frames to render before the screenshot (1 to 1000; needs --screenshot)")
      ->check(FramesCheck);
  cmd->add_option("--script", opts->script, "Replay a scripted drag (see docs in gui/) before the screenshot")
      ->check(PathCheck);
  const std::string default_results = DefaultGuiResultsPath();
  opts->results = default_results;
  cmd->add_option(
      "--results", opts->results,
      "Append the evaluation's trials to this results CSV (default: the per-user data folder, " +
          (default_results.empty() ? std::string("$XDG_DATA_HOME/kinhaptics/results.csv") : default_results) +
          "; shown in the Evaluation panel)");
  cmd->add_option("--participant", opts->participant, "Participant or session label of the recorded trials")
      ->capture_default_str();
  cmd->add_option("--haply", opts->haply_port,
                  "Use the Haply 2DIY on this serial port (e.g. /dev/ttyACM0) instead of the OpenHaptics stylus");
  auto size = std::make_shared<std::string>("1600x900");
  cmd->add_option("--size", *size, "Window size WxH [px]");
  cmd->add_flag("--force", opts->force, "Let --screenshot replace an existing results file");
  cmd->callback([&run, gui, opts, size, cmd, default_results] {
    int w = 0, h = 0;
    // At most 4K: the software renderer's buffers grow with W x H (8192x8192 took 3.3 GB).
    if (auto why = SizeCheck(*size, &w, &h); !why.empty()) throw CLI::ValidationError("--size", why);
    if (opts->results.empty()) {
      throw CLI::ValidationError("--results",
                                 default_results.empty() && cmd->count("--results") == 0
                                     ? "no per-user data folder (HOME and XDG_DATA_HOME unset): give --results FILE.csv"
                                     : "expected a file path, got ''");
    }
    if (cmd->count("--frames") > 0 && opts->screenshot.empty()) {
      throw CLI::ValidationError("--frames",
                                 "counts the frames before --screenshot, which is not given (got --frames " +
                                     std::to_string(opts->frames) + ")");
    }
    if (auto e = CheckPathUses({{"scene", opts->scene, PathUse::kInput},
                                {"--script", opts->script, PathUse::kInput},
                                {"--screenshot", opts->screenshot, PathUse::kOutput},
                                {"--results", opts->results, PathUse::kAppend}},
                               opts->force)) {
      throw CLI::ValidationError(*e);
    }
    if (cmd->count("--results") == 0) MakeDataFolder(opts->results);
    if (cmd->count("--haply") > 0 && opts->haply_port.empty()) {
      throw CLI::ValidationError("--haply", "expected a serial port path, got ''");
    }
    opts->width = w;
    opts->height = h;
    opts->explicit_verb = true;
    run = [gui, opts] {
      if (gui == nullptr) {
        std::cerr << "kinhaptics: this build has no GUI (configured with KINHAPTICS_BUILD_GUI=OFF)\n";
        return kExitFailure;
      }
      return gui(*opts);
    };
  });
}

int RunCli(int argc, char** argv, GuiEntry gui) {
  // SIGINT / SIGTERM: zero force to every open device before the process ends (a board holds its torque).
  haptics::InstallStopSignals();
  CLI::App app{"kinhaptics: feel the kinematics of a serial RR arm and a five-bar linkage"};
  app.set_help_all_flag("--help-all", "Help for every verb");
  app.require_subcommand(0, 1);
  VerbRun run;
  AddKinematicsVerb(app, run);
  AddMapVerb(app, run);
  AddRunVerb(app, run);
  AddReportVerb(app, run);
  AddCompareVerb(app, run);
  AddPlotVerb(app, run);
  AddCheckVerb(app, run);
  AddGuiVerb(app, run, gui);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "kinhaptics: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  }
  if (!run) {
    if (gui != nullptr) {
      GuiOptions defaults;
      MakeDataFolder(defaults.results);
      return gui(defaults);
    }
    std::cout << app.help();
    return kExitOk;
  }
  try {
    return run();
  } catch (const CLI::Error& e) {
    std::cerr << "kinhaptics: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "kinhaptics: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "kinhaptics: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace kinhaptics::cli
