#pragma once
/// The colours of kinhaptics' pictures, in one place below gui/ so that the `map` and `report` figures and
/// the GUI's legend can share them. The curve and aspect colours are the GUI's (gui/src/map_layers.cpp,
/// gui/src/mesh.cpp's DefinerColour, same numbers); the figures add a dark casing under the light ones
/// (white, cyan, light grey) so that they stay visible on white paper.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace kinhaptics::scenes {

/// RGBA, 0..1 per channel.
struct Color {
  double r = 0, g = 0, b = 0, a = 1;
};

inline constexpr Color kInk{0.10, 0.10, 0.10};       ///< text, frames, axes
inline constexpr Color kPaper{1.0, 1.0, 1.0};        ///< figure ground
inline constexpr Color kGridColor{0.88, 0.88, 0.88}; ///< grid lines
inline constexpr Color kCasing{0.15, 0.15, 0.15};    ///< under light curves on paper

/// Curves, as the GUI draws them: parallel (type 2, det A = 0) solid magenta, serial (type 1, det J = 0 or
/// det B = 0) dashed white, joint limits dashed cyan, the reach boundary (union of the modes) light grey.
inline constexpr Color kParallelSingularColor{1.0, 0.15, 0.55};
inline constexpr Color kSerialSingularColor{1.0, 1.0, 1.0};
inline constexpr Color kJointLimitColor{0.2, 0.85, 1.0};
inline constexpr Color kReachBoundaryColor{0.75, 0.75, 0.78};
/// Cells no solution reaches (in the panel's modes), and reachable cells that belong to no aspect.
inline constexpr Color kUnreachableColor{0.90, 0.90, 0.90};
inline constexpr Color kNoAspectColor{0.42, 0.42, 0.42};

/// Aspect tints (the GUI's kAspectTints); aspect k gets kAspectTints[k % size]. The modes layer uses them too.
inline constexpr std::array<Color, 6> kAspectTints{{{0.30, 0.55, 0.95},
                                                    {0.95, 0.75, 0.20},
                                                    {0.65, 0.35, 0.90},
                                                    {0.20, 0.80, 0.85},
                                                    {0.90, 0.45, 0.75},
                                                    {0.60, 0.60, 0.60}}};

/// Input devices in the report's figures (mouse blue, stylus orange, scripted hand grey: Okabe-Ito).
inline constexpr Color kMouseColor{0.0, 0.45, 0.70};
inline constexpr Color kStylusColor{0.90, 0.62, 0.0};
inline constexpr Color kScriptedColor{0.45, 0.45, 0.45};

/// Green (definer 1, safe) to red (definer 0, dangerous) through yellow, the cue colour of docs/CONVENTIONS.md; the
/// GUI's DefinerColour. A non-finite d is treated as 0 (dangerous).
inline Color DefinerColor(double d) {
  d = std::isfinite(d) ? std::clamp(d, 0.0, 1.0) : 0.0;
  if (d >= 0.5) return {0.1 + 0.8 * 2 * (1 - d), 0.85, 0.1};
  return {0.9, 0.05 + 0.8 * 2 * d, 0.05};
}

/// A colour as 8-bit channels (rounded).
inline std::uint8_t ColorByte(double v) { return static_cast<std::uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); }

}  // namespace kinhaptics::scenes
