#pragma once
// Private to cli/: `compare --plot`: both end-effector paths over the case's workspace map, and the
// proxy-to-E lag and the force sent against time, kinematic and dynamic, drawn with figure.h (PNG, SVG or
// PDF by the path's extension).
#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/scenes/compare.h"
#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::figures {

/// Draws and writes the figure; the reason when it cannot be written. `panel_modes` (optional) receives the
/// map modes of the path panels (trajectory_plot.h: one per mode E is in, in the order first visited).
std::optional<std::string> WriteCompareFigure(const scenes::Scene& scene, const scenes::StudyCase& c,
                                              const scenes::CompareResult& r, const std::string& path,
                                              std::vector<int>* panel_modes = nullptr);

}  // namespace kinhaptics::figures
