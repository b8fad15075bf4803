#include "kinhaptics/cli/cli.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <utility>
#include <variant>

#include "cli_verbs.h"
#include "kinhaptics/haptics/exit_guard.h"
#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::cli {

std::optional<Scene> LoadSceneOrSay(const std::string& path) {
  SceneResult loaded = LoadScene(path);
  if (auto* e = std::get_if<ParseError>(&loaded)) {
    std::cerr << e->ToString() << "\n";
    return std::nullopt;
  }
  return std::get<Scene>(std::move(loaded));
}

void AddGuiVerb(CLI::App& app, VerbRun& run, GuiEntry gui) {
  auto* cmd = app.add_subcommand("gui", "Open the interactive application (serial arm left, five-bar right)");
  auto opts = std::make_shared<GuiOptions>();
  cmd->add_option("scene", opts->scene, "Scene file (TOML); default: the default scene");
  // An empty path is a typo (an unset shell variable), not "no file": refused like any malformed value.
  const auto path = [](const std::string& text) { return text.empty() ? std::string("expected a file path, got ''") : std::string(); };
  cmd->add_option("--screenshot", opts->screenshot, "Render, save the last frame to this PNG and exit")->check(path);
  cmd->add_option("--frames", opts->frames, "Frames to render before the screenshot")->check(CLI::Range(1, 100000));
  cmd->add_option("--script", opts->script, "Replay a scripted drag (see docs in gui/) before the screenshot")
      ->check(path);
  cmd->add_option("--results", opts->results, "Append the evaluation's trials to this results CSV")
      ->capture_default_str();
  cmd->add_option("--participant", opts->participant, "Participant or session label of the recorded trials")
      ->capture_default_str();
  cmd->add_option("--haply", opts->haply_port,
                  "Use the Haply 2DIY on this serial port (e.g. /dev/ttyACM0) instead of the OpenHaptics stylus");
  auto size = std::make_shared<std::string>("1600x900");
  cmd->add_option("--size", *size, "Window size WxH [px]");
  cmd->callback([&run, gui, opts, size, cmd] {
    int w = 0, h = 0;
    char x = 0;
    std::istringstream is(*size);
    // At most 4K: the software renderer's buffers grow with W x H (8192x8192 took 3.3 GB).
    if (!(is >> w >> x >> h) || x != 'x' || w < 64 || h < 64 || w > 3840 || h > 2160 || !is.eof()) {
      throw CLI::ValidationError("--size", "expected WxH with 64 <= W <= 3840 and 64 <= H <= 2160, got '" + *size + "'");
    }
    if (opts->results.empty()) throw CLI::ValidationError("--results", "expected a file path, got ''");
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
