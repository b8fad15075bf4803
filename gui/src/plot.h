#pragma once
// A line plot with axes for the panels (paper Figs. 3 and 11): frame, ticks with values, axis names with
// units, the title above the plot (never over the curve), optional vertical marks (the live value, factors).
// Dear ImGui only; call it inside a window.

#include <span>

namespace kinhaptics::gui {

struct PlotMark {
  double x = 0;         ///< where, in x units
  unsigned colour = 0;  ///< ImU32
  bool dashed = false;
  const char* label = nullptr;  ///< written at the top of the mark, or nullptr
};

struct PlotAxes {
  const char* title = "";   ///< above the plot; names the y axis with its unit (nothing is drawn over the curve)
  const char* x_name = "";  ///< under the x axis, with its unit, e.g. "theta1 [deg]"
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
  int x_ticks = 5, y_ticks = 3;  ///< tick count including both ends
  const char* x_format = "%.0f";
  const char* y_format = "%.1f";
  float height_px = 110;  ///< the plot area and its axes; the width is the panel's
};

/// Plots ys (evenly spaced over [x_min, x_max]) with axes, and the marks.
void PlotWithAxes(const char* id, std::span<const float> ys, const PlotAxes& axes, std::span<const PlotMark> marks);

}  // namespace kinhaptics::gui
