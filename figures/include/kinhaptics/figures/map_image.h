#pragma once
// The workspace-map figures of `kinhaptics map` (mechanisms/workspace_map.h), the paper's Figs. 2, 3, 5 and
// 7: the cells coloured by an index, a mode or an aspect, the singular curves and joint limits drawn as
// vectors over them, axes in metres, a legend in the GUI's colours (palette.h) and a title, written as PNG,
// SVG or PDF by the output's extension (figure.h).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "kinhaptics/figures/figure.h"
#include "kinhaptics/figures/palette.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::figures {

/// What the picture shows.
enum class MapLayer { kIndex, kModes, kAspects };
/// Which index the index layer colours (green = 1 safe, red = 0 dangerous).
enum class MapIndex { kJ, kA, kB, kProduct, kLimit };

struct MapImageOptions {
  MapLayer layer = MapLayer::kIndex;
  MapIndex index = MapIndex::kJ;  ///< kJ for the serial arm; kA, kB, kProduct for the five-bar; kLimit both
  int mode = -1;                  ///< one mode index, or -1: the index layer shows the best mode per cell,
                                  ///< the modes and aspects layers one panel per mode
  int aspect = -1;                ///< aspects layer: only this aspect (map.aspects' order) tinted; -1: all
  std::string title;              ///< the mechanism and its geometry (first line of the title)
};

/// A linkage as a figure's title names it, lengths to 3 significant digits: "Serial RR arm, L1 = 0.2 m, L2 =
/// 0.15 m", "Five-bar, L0..L4 = 0.1, 0.12, 0.12, 0.16, 0.16 m".
std::string LinkageTitle(const mechanisms::Linkage& linkage);
/// The first line of a map figure's title (MapImageOptions::title): LinkageTitle, then each enabled joint
/// limit (", θ1 ∈ [-1.57, 1.57] rad", no-break spaces keeping it on one line), or ", no joint limits".
std::string MapTitle(const mechanisms::Linkage& linkage);

/// Modes shown, one panel each: {-1} (the union) or {mode} for the index layer and a chosen mode, else
/// every mode of the map.
std::vector<int> MapPanels(const mechanisms::WorkspaceMap& map, const MapImageOptions& options);
/// The cells of one panel as RGB (3 bytes per cell, row 0 at the top = largest y), nx x ny.
std::vector<std::uint8_t> MapPanelCells(const mechanisms::WorkspaceMap& map, const MapImageOptions& options,
                                        int panel_mode);
/// The same cells as Cairo's RGB24 pixels (0x00RRGGBB), what the figures draw.
std::vector<std::uint32_t> MapPanelPixels(const mechanisms::WorkspaceMap& map, const MapImageOptions& options,
                                          int panel_mode);
/// For tests: whether MapPanelPixels and the figures may colour cells with AVX2 where the CPU has it (they
/// do by default; the SSE2 and scalar loops give the same colours).
void SetCellsAvx2ForTesting(bool allowed);
/// The layer's line of the title ("layer index: index_j = |sin theta2|, best of both postures").
std::string MapLayerTitle(const mechanisms::WorkspaceMap& map, const MapImageOptions& options);

/// The GUI's line for a curve of the map (legend.h: colour, width, dashes, with a dark casing).
LineStyle MapCurveStyle(mechanisms::CurveKind kind);
/// Strokes the map's curves on ax, clipped to ax.area: for mode < 0 the reach boundary first, then every curve;
/// for a mode, that mode's curves and those of every mode (the boundary, which is the union's, left out unless
/// union_boundary). A curve that would lie wholly under another, or on one stroked before, is left out.
void DrawMapCurves(Figure& fig, const mechanisms::WorkspaceMap& map, const PlotAxes& ax, int mode,
                   bool union_boundary = false);
/// Whether DrawMapCurves strokes map.curves[index] on the panel of `mode` (the legend names only those).
bool MapCurveDrawn(const mechanisms::WorkspaceMap& map, std::size_t index, int mode, bool union_boundary = false);

using MapFigureSize = FigureSize;
/// Draws and writes the figure (format by path's extension); the reason when it cannot be written.
std::optional<std::string> WriteMapFigure(const mechanisms::WorkspaceMap& map, const MapImageOptions& options,
                                          const std::string& path, MapFigureSize* size = nullptr);

}  // namespace kinhaptics::figures
