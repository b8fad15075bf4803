#pragma once
// What one frame draws besides the ImGui panels: built by the App (no OpenGL), drawn by the GlRenderer.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "camera.h"
#include "mesh.h"

namespace kinhaptics::gui {

/// An RGBA image laid on the plane over a rectangle of the world frame (a map layer).
struct PlaneImage {
  std::vector<std::uint8_t> rgba;  ///< width * height * 4 bytes, row 0 at y = lo.y()
  int width = 0, height = 0;
  std::uint64_t version = 0;                     ///< bumped whenever rgba changes (the renderer re-uploads then)
  Eigen::Vector2d lo = Eigen::Vector2d::Zero();  ///< world corner at texel (0, 0) [m]
  Eigen::Vector2d hi = Eigen::Vector2d::Zero();  ///< world corner at texel (width, height) [m]
  double z = 0;                                  ///< height of the plane it lies in [m]
  bool visible = false;
};

struct FrameGeometry {
  Viewport view;  ///< where the 3-D view is in the framebuffer [px]
  Camera camera;
  Rgba background{0.13f, 0.14f, 0.16f, 1.f};
  Mesh opaque;                     ///< depth-tested, written first
  Mesh overlay;                    ///< flat marks on the plane over the maps (curves, trajectory), depth-tested
  Mesh transparent;                ///< blended, no depth writes, drawn last (ghosts, tints)
  std::array<PlaneImage, 2> maps;  ///< one per mechanism
};

}  // namespace kinhaptics::gui
