#pragma once
// The map layers under a mechanism: mechanisms::MapBuilder recomputes the workspace map when the parameters
// change (its buffers are reused, so a slider can move every frame); the layers are painted into an RGBA
// image laid on the plane, and the curves (singularities, joint limits, reach boundary) become ribbons.

#include <Eigen/Core>
#include <cstdint>

#include "frame.h"
#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/figures/legend.h"
#include "kinhaptics/mechanisms/workspace_map.h"
#include "mesh.h"

namespace kinhaptics::gui {

/// Which layers are drawn (the View panel's check boxes).
struct MapLayerToggles {
  bool reachable = true;   ///< the reachable region of the shown mode, and the union of all modes in grey
  bool index = true;       ///< the active definer as a green-to-red colour map
  bool singular = true;    ///< singularity curves: serial (type 1) dashed, parallel (type 2) solid
  bool aspects = false;    ///< the aspects as tints
  bool limits = true;      ///< joint-limit boundaries
  bool ghosts = true;      ///< five-bar: the other assembly mode and working modes as ghosts
  bool all_modes = false;  ///< the singular curves of every mode at once (the paper's Fig. 7), not only the shown one
  int shown_mode = -1;     ///< mode index shown; -1: the mechanism's current mode
};

/// Grid size of the GUI's maps [cells per side]: 4 mm cells over the default serial box. While a slider
/// moves, the maps are recomputed at kMapCellsDragging (2.9 times fewer cells) and refined once it rests.
inline constexpr int kMapCells = 192;
inline constexpr int kMapCellsDragging = 112;

class MapLayers {
 public:
  /// Recomputes the map when the geometry or limits changed, repaints `image` when anything shown changed.
  /// mode: the mode index to show (mechanisms' order). offset: W's origin in the world [m].
  /// Returns true when the map was recomputed.
  bool Update(const engine::SimulationParams& params, int cells, int mode, mechanisms::RenderingMode rendering,
              const MapLayerToggles& toggles, const Eigen::Vector2d& offset, PlaneImage* image);
  /// Adds the curves of the shown mode to `overlay` in the plane z, `width` [m] wide.
  void AddCurves(Mesh& overlay, const MapLayerToggles& toggles, int mode, const Eigen::Vector2d& offset, double width,
                 double z) const;
  const mechanisms::WorkspaceMap& map() const { return map_; }
  bool valid() const { return valid_; }
  /// Definer of the rendering mode in cell k of mode `mode` (0 where unreachable).
  double CellDefiner(int mode, int k, mechanisms::RenderingMode rendering) const;
  /// Recomputes done so far.
  std::uint64_t recomputes() const { return recomputes_; }

 private:
  void Paint(int mode, mechanisms::RenderingMode rendering, const MapLayerToggles& toggles, PlaneImage* image);

  mechanisms::MapBuilder builder_;
  mechanisms::WorkspaceMap map_;
  bool valid_ = false;
  mechanisms::Linkage linkage_;  // the geometry map_ was computed for (when valid_)
  // What the image shows, to repaint only on change.
  int painted_mode_ = -2;
  mechanisms::RenderingMode painted_rendering_ = mechanisms::RenderingMode::kComposed;
  MapLayerToggles painted_toggles_;
  std::uint64_t recomputes_ = 0;
  bool dirty_ = true;
};

}  // namespace kinhaptics::gui
