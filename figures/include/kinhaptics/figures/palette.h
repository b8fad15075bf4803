#pragma once
/// The colours of kinhaptics' figures as Cairo wants them (0..1 doubles). Every colour that the GUI's legend
/// also shows (the definer ramp, the curves, the aspect tints, the outline under light lines) is read from
/// legend.h, the table the GUI reads, so that a colour means the same thing in the view and on paper; the
/// rest (paper, ink, the report's device colours) is the figures' own.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

#include "kinhaptics/figures/legend.h"

namespace kinhaptics::figures {

/// RGBA, 0..1 per channel.
struct Color {
  double r = 0, g = 0, b = 0, a = 1;
};

/// An 8-bit legend colour as a figure colour.
inline constexpr Color ToColor(const LegendRgb& c) { return {c.r / 255.0, c.g / 255.0, c.b / 255.0, 1.0}; }
/// The colour of the legend entry with this key (legend.h); black for an unknown key.
/// (No pointer test: GCC 12 with -fsanitize=undefined does not take `pointer != nullptr` as a constant
/// expression, which broke the asan preset's build.)
inline constexpr Color LegendColor(std::string_view key) {
  for (const LegendEntry& e : kLegendEntries) {
    if (e.key == key) return ToColor(e.colour);
  }
  return Color{0, 0, 0, 1};
}

inline constexpr Color kInk{0.10, 0.10, 0.10};             ///< text, frames, axes
inline constexpr Color kPaper{1.0, 1.0, 1.0};              ///< figure ground
inline constexpr Color kGridColor{0.88, 0.88, 0.88};       ///< grid lines
inline constexpr Color kCasing = ToColor(kLegendOutline);  ///< under light curves: the GUI's outline

/// Curves, as the GUI draws them (legend.h): parallel (type 2, det A = 0) solid magenta, serial (type 1,
/// det J = 0 or det B = 0) dashed white, joint limits dashed cyan; the reach boundary (union of the modes) is
/// the figures' own light grey.
inline constexpr Color kParallelSingularColor = LegendColor("parallel_singularity");
inline constexpr Color kSerialSingularColor = LegendColor("serial_singularity");
inline constexpr Color kJointLimitColor = LegendColor("joint_limit");
inline constexpr Color kReachBoundaryColor{0.75, 0.75, 0.78};
/// Cells no solution reaches (in the panel's modes), and reachable cells that belong to no aspect.
inline constexpr Color kUnreachableColor{0.90, 0.90, 0.90};
inline constexpr Color kNoAspectColor{0.42, 0.42, 0.42};
/// With one aspect shown: the rest of the workspace (reached in some mode) around it, a pale ground.
inline constexpr Color kOutsideAspectColor{0.96, 0.92, 0.82};

/// Aspect k's tint: legend.h's kAspectTints[k % 12], as the GUI paints it. The modes layer uses them too.
inline constexpr Color AspectTint(std::size_t k) { return ToColor(kAspectTints[k % kAspectTints.size()]); }

/// Input devices in the report's figures (mouse blue, stylus orange, Haply bluish green, scripted hand grey:
/// Okabe-Ito).
inline constexpr Color kMouseColor{0.0, 0.45, 0.70};
inline constexpr Color kStylusColor{0.90, 0.62, 0.0};
inline constexpr Color kHaplyColor{0.0, 0.62, 0.45};
inline constexpr Color kScriptedColor{0.45, 0.45, 0.45};

/// Green (definer 1, safe) to red (definer 0, dangerous) through yellow, the cue colour of docs/CONVENTIONS.md: the
/// legend's ramp (LegendRampColour, what the GUI's DefinerColour reads). A non-finite d is 0 (dangerous).
inline Color DefinerColor(double d) { return ToColor(LegendRampColour(d)); }

/// A colour as 8-bit channels (rounded).
inline std::uint8_t ColorByte(double v) {
  if (!(v > 0.0)) return 0;  // also NaN
  if (v >= 1.0) return 255;
  return static_cast<std::uint8_t>(v * 255.0 + 0.5);
}

}  // namespace kinhaptics::figures
