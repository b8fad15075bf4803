#pragma once
// The legend of the map layers: one table that the GUI's 3-D view (gui/src/map_layers.cpp, its legend box)
// and the `map` pictures both read, so that a colour and a line style mean the same thing everywhere.
// Each row: the layer it belongs to (the GUI's `layer NAME` toggle and the status JSON's "legend"), a key
// of its own, the text a reader sees, its colour (8-bit sRGB), how it is drawn, and the dark outline that
// keeps a line readable over any background (light picture, dark view, green-to-red map).
// Header only, no dependencies: scenes/ and gui/ include it; nothing here links anything.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace kinhaptics::figures {

struct LegendRgb {
  std::uint8_t r = 0, g = 0, b = 0;
  constexpr bool operator==(const LegendRgb&) const = default;
};

/// How an entry is drawn (and its swatch in a legend).
enum class LegendStyle {
  kRamp,        ///< the definer's colour map, 0 (danger, red) .. 1 (safe, green): see LegendRampColour
  kFill,        ///< a flat area
  kTints,       ///< areas in the kAspectTints, one per aspect
  kSolidLine,   ///< a line, width_px wide, over an outline 2 px wider
  kDashedLine,  ///< the same, dashed: dash_on_px drawn, dash_off_px skipped
  kGhostLine,   ///< a thin translucent outline of a linkage (five-bar ghosts)
};

struct LegendEntry {
  std::string_view layer;  ///< the layer toggle: reachable, index, singular, limits, aspects, ghosts
  std::string_view key;    ///< unique: index, reachable, other_modes, serial_singularity, ...
  std::string_view label;  ///< what the reader sees (mechanism-neutral; the GUI adds the definer's name)
  LegendRgb colour;
  LegendStyle style;
  double width_px = 0;  ///< nominal line width at 1x [px]; 0 for areas
  double dash_on_px = 0, dash_off_px = 0;
  bool serial = true;   ///< the entry applies to the serial arm
  bool fivebar = true;  ///< ... and to the five-bar
};

/// Outline under every line entry (and around labels): near black, so a white or cyan line stays readable
/// on the light `map` picture and a line of any colour on the index map.
inline constexpr LegendRgb kLegendOutline{12, 12, 14};

/// The entries, in the order a legend lists them.
inline constexpr std::array<LegendEntry, 9> kLegendEntries{{
    {"index", "index", "definer d", {0, 0, 0}, LegendStyle::kRamp, 0, 0, 0, true, true},
    {"reachable", "reachable", "reachable, shown mode", {110, 110, 110}, LegendStyle::kFill, 0, 0, 0, true, true},
    {"reachable",
     "other_modes",
     "reachable in another mode only",
     {70, 70, 72},
     LegendStyle::kFill,
     0,
     0,
     0,
     true,
     true},
    {"singular",
     "serial_singularity",
     "serial singularity (type 1)",
     {255, 255, 255},
     LegendStyle::kDashedLine,
     2,
     12,
     12,
     true,
     true},
    {"singular",
     "parallel_singularity",
     "parallel singularity (type 2)",
     {255, 38, 140},
     LegendStyle::kSolidLine,
     3,
     0,
     0,
     false,
     true},
    {"limits", "joint_limit", "joint-limit boundary", {51, 217, 255}, LegendStyle::kDashedLine, 2, 6, 6, true, true},
    {"aspects", "aspects", "aspects, one tint each", {77, 140, 242}, LegendStyle::kTints, 0, 0, 0, true, true},
    {"ghosts", "assembly_ghost", "other assembly mode", {242, 217, 89}, LegendStyle::kGhostLine, 2, 0, 0, false, true},
    {"ghosts", "working_ghost", "other working modes", {191, 191, 242}, LegendStyle::kGhostLine, 2, 0, 0, false, true},
}};

/// Distinct aspect tints (Okabe-Ito, then Tol's muted palette): none pure green or red, to stay apart from the
/// index ramp, none close to the line entries' white, magenta or cyan.
inline constexpr std::array<LegendRgb, 12> kAspectTints{{{230, 159, 0},
                                                         {86, 180, 233},
                                                         {0, 158, 115},
                                                         {240, 228, 66},
                                                         {213, 94, 0},
                                                         {204, 121, 167},
                                                         {153, 153, 51},
                                                         {136, 204, 238},
                                                         {68, 170, 153},
                                                         {221, 204, 119},
                                                         {170, 68, 153},
                                                         {117, 112, 179}}};

/// The ramp's three stops: d = 0 red (dangerous), d = 0.5 yellow, d = 1 green (safe).
inline constexpr LegendRgb kRampDanger{230, 13, 13};
inline constexpr LegendRgb kRampMiddle{230, 217, 26};
inline constexpr LegendRgb kRampSafe{26, 217, 26};

/// Colour of definer d on the ramp, linear between the stops; d clamped to [0, 1], non-finite d is 0 (danger).
inline LegendRgb LegendRampColour(double d) {
  const double t = std::isfinite(d) ? std::clamp(d, 0.0, 1.0) : 0.0;
  const LegendRgb& a = t < 0.5 ? kRampDanger : kRampMiddle;
  const LegendRgb& b = t < 0.5 ? kRampMiddle : kRampSafe;
  const double u = t < 0.5 ? t / 0.5 : (t - 0.5) / 0.5;
  auto mix = [u](std::uint8_t x, std::uint8_t y) {
    return static_cast<std::uint8_t>(std::lround(x + (static_cast<double>(y) - x) * u));
  };
  return {mix(a.r, b.r), mix(a.g, b.g), mix(a.b, b.b)};
}

/// The entry with this key; nullptr when there is none.
inline constexpr const LegendEntry* FindLegendEntry(std::string_view key) {
  for (const LegendEntry& e : kLegendEntries) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

}  // namespace kinhaptics::figures
