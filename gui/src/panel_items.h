#pragma once
// Private to the panels (panels.cpp, linkage_panels.cpp): the items every panel draws the same way, and the
// degrees the panels show for the radians stored.

#include <imgui.h>

#include <string>

#include "kinhaptics/mechanisms/frames.h"
#include "panels.h"

namespace kinhaptics::gui::panel_items {

inline float Deg(double rad) { return static_cast<float>(rad * mechanisms::kDegPerRad); }
inline double Rad(double deg) { return deg / mechanisms::kDegPerRad; }
/// A collapsing header; all of them open while the script's `panels open` lasts. Each one drawn is noted
/// (PanelUi::NoteHeader).
bool Header(PanelUi& ui, const char* label, ImGuiTreeNodeFlags flags = 0);
/// The line of text just drawn, noted like a header (by its text), so that a script can tell it was on screen.
void NoteLine(PanelUi& ui, const std::string& text);
/// A wrapped line in the error colour.
void ErrorText(const std::string& text);

}  // namespace kinhaptics::gui::panel_items
