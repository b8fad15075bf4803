#pragma once
// Private to scenes/: rasterizes workspace maps (mechanisms/workspace_map.h) to RGB images like the paper's
// Figs. 2, 5, 6, 7 (index colour map, singularity curves, modes or aspects as tints, a title and a legend in a
// built-in 5x7 bitmap font) and writes them as PNG with stb_image_write.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::scenes {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const Rgb&) const = default;
};

/// 8-bit RGB image, row 0 at the top.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< 3 bytes per pixel, row-major
  void Resize(int w, int h, Rgb fill);
  void Set(int x, int y, Rgb c);  ///< ignores pixels outside the image
  Rgb At(int x, int y) const;
};

/// What the picture shows.
enum class MapLayer { kIndex, kModes, kAspects };
/// Which index the index layer colours (green = 1 safe, red = 0 dangerous).
enum class MapIndex { kJ, kA, kB, kProduct, kLimit };

struct MapImageOptions {
  MapLayer layer = MapLayer::kIndex;
  MapIndex index = MapIndex::kJ;  ///< kJ for the serial arm; kA, kB, kProduct for the five-bar; kLimit both
  int mode = -1;                  ///< one mode index, or -1: the index layer shows the best mode per cell,
                                  ///< the modes and aspects layers one panel per mode
  std::string title;              ///< first lines of the picture (mechanism, lengths, limits)
};

// Colours of the picture; the curves use pure colours so that tests can find them.
inline constexpr Rgb kUnreachableColor{225, 225, 225};  ///< neutral background: no solution in the panel's mode(s)
inline constexpr Rgb kNoAspectColor{150, 150, 150};     ///< reachable but on a singularity / below resolution
inline constexpr Rgb kSerialCurveColor{0, 0, 0};        ///< type-1 (det J = 0, det B = 0), solid
inline constexpr Rgb kParallelCurveColor{0, 0, 255};    ///< type-2 (det A = 0), solid
inline constexpr Rgb kLimitCurveColor{255, 0, 255};     ///< joint limits, dashed
inline constexpr Rgb kReachCurveColor{90, 90, 90};      ///< boundary of the union of the modes, thin

/// Green-to-red colour map: index 0 red (dangerous), 0.5 yellow, 1 green (safe); clamped to [0, 1].
Rgb IndexColor(double index);

/// Renders the map. Panels are nx x ny pixels, one pixel per cell, y up.
RgbImage RenderMapImage(const mechanisms::WorkspaceMap& map, const MapImageOptions& options);

/// Writes the image as PNG; the reason ("PATH: cannot write the PNG: ...") when the file cannot be written.
std::optional<std::string> WritePng(const std::string& path, const RgbImage& image);

/// Text in the built-in 5x7 font (upper case; lower case is drawn as upper case), scale x scale pixels per dot.
void DrawText(RgbImage& image, int x, int y, std::string_view text, Rgb color, int scale);
/// Width [px] of text drawn at scale: 6 * scale per character.
int TextWidth(std::string_view text, int scale);

}  // namespace kinhaptics::scenes
