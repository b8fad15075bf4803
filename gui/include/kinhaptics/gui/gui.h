#pragma once
/// The GUI's entry point for the `kinhaptics` command line (cli::RunCli): a GLFW window with an OpenGL
/// 3.3 core context and Dear ImGui panels, the serial arm on the left and the five-bar on the right.

#include "kinhaptics/cli/cli.h"

namespace kinhaptics::gui {

/// Opens the window and runs until it is closed, or, with options.screenshot, renders the frames (after the
/// script, if any), writes the last one as a PNG with a JSON status file beside it (FILE.png.json) and
/// returns. Without a display: `kinhaptics` with no arguments says so in one line and runs the default study
/// case headless; an explicit `kinhaptics gui` returns kExitFailure with one line on stderr.
int RunGui(const cli::GuiOptions& options);

}  // namespace kinhaptics::gui
