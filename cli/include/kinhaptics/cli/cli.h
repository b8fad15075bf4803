#pragma once
/// The `kinhaptics` command line: verbs kinematics, map, run, report and gui (CLI11). Exit codes:
/// 0 success, 2 bad input (one line on stderr naming the field and value), 1 a failure at run time.

#include <string>

namespace kinhaptics::cli {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

/// Where the GUI records trials unless told (--results): $XDG_DATA_HOME/kinhaptics/results.csv, else
/// $HOME/.local/share/kinhaptics/results.csv; "" when neither is set (then --results is needed).
std::string DefaultGuiResultsPath();

/// Options of `kinhaptics gui`, filled by the CLI and handed to the GUI's entry point.
struct GuiOptions {
  std::string scene;       ///< scene file; empty: the default scene
  std::string screenshot;  ///< write the last frame to this PNG and exit; empty: interactive
  std::string script;      ///< replay a scripted drag first
  /// Results CSV the evaluation appends its trials to: --results, else the per-user data folder's
  /// (DefaultGuiResultsPath()), never the current folder unasked.
  std::string results = DefaultGuiResultsPath();
  std::string participant = "gui";  ///< participant or session label of those trials
  std::string haply_port;           ///< --haply: the Haply 2DIY's serial port instead of the OpenHaptics stylus
  int frames = 3;                   ///< frames to render before the screenshot
  int width = 1600;                 ///< window / framebuffer size [px]
  int height = 900;
  bool explicit_verb = false;  ///< false when `kinhaptics` ran with no arguments
  bool force = false;          ///< --force: --screenshot may replace a results file
};

/// The GUI's entry point; nullptr in a build without the GUI (the headless binary).
using GuiEntry = int (*)(const GuiOptions&);

/// Parses argv and runs the verb. With no arguments: the GUI on the default scene (or, without GUI, help).
int RunCli(int argc, char** argv, GuiEntry gui);

}  // namespace kinhaptics::cli
