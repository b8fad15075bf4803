#pragma once
// The GUI's widget for one row of the parameter table (scenes/params.h): typed, straight from and into the
// row's accessor (no text in between), in the row's shown unit (degrees for an angle stored in radians).

#include <set>
#include <string>

#include "kinhaptics/scenes/params.h"

namespace kinhaptics::gui {

/// Draws row's widget over p (a copy the caller validates and commits): a slider for a number (index: the
/// link of a masses row), a checkbox and a min/max drag [deg] for stops, radio buttons for a choice of two
/// words and a combo for more, text only for a row that is not editable. Hovering names the row's key and
/// unit. True when the user changed p. Notes the key as shown (ShownParams).
bool ParamSlider(const scenes::ParamRow& row, engine::SimulationParams& p, int index = 0);
/// The key a widget of row stands for: "serial.l1", or "serial.masses[1]" for a mass.
std::string ParamField(const scenes::ParamRow& row, int index);
/// Every key (ParamField) a ParamSlider has drawn in this process: which parameters the GUI shows.
const std::set<std::string, std::less<>>& ShownParams();

}  // namespace kinhaptics::gui
