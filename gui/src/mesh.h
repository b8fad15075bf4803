#pragma once
// CPU-side geometry of one frame: coloured triangles in the world frame, built by the app each frame and
// uploaded by the renderer. Shading is baked into the vertex colours (one fixed light), so one shader does.

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "kinhaptics/figures/legend.h"

namespace kinhaptics::gui {

/// The point p of the plane [m] lifted to height z [m] (world frame, z up).
inline Eigen::Vector3d At(const Eigen::Vector2d& p, double z) { return {p.x(), p.y(), z}; }

/// RGBA colour, 0..1 per channel.
struct Rgba {
  float r = 1, g = 1, b = 1, a = 1;
};
/// Packs a colour as 0xAABBGGRR (the byte order OpenGL reads with GL_UNSIGNED_BYTE).
std::uint32_t Pack(const Rgba& c);
/// Colour c lit by the fixed light on a face with this normal (what the renderer shows for opaque faces).
Rgba Shaded(const Rgba& c, const Eigen::Vector3d& normal);
/// Green (definer 1, safe) to red (definer 0, dangerous) through yellow: the cue colour of CONVENTIONS.md.
Rgba DefinerColour(double definer, float alpha = 1);
/// A legend colour (scenes/legend.h, 8-bit) as an Rgba.
Rgba FromLegend(const figures::LegendRgb& c, float alpha = 1);

struct Vertex {
  float x, y, z;
  std::uint32_t rgba;
};

/// A list of triangles (three vertices each) in the world frame [m].
class Mesh {
 public:
  void Clear() { vertices_.clear(); }
  std::span<const Vertex> vertices() const { return vertices_; }
  std::size_t triangle_count() const { return vertices_.size() / 3; }

  void AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Rgba& col);
  /// Quad a-b-c-d (counter-clockwise seen from its front).
  void AddQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Eigen::Vector3d& d,
               const Rgba& col);
  /// Box of square-ish cross-section width x height [m] from p0 to p1 (in the plane), bottom at z0; shaded.
  void AddBar(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double width, double z0, double height,
              const Rgba& col);
  /// Vertical cylinder of radius r from z0 to z1 around c; shaded.
  void AddCylinder(const Eigen::Vector2d& c, double radius, double z0, double z1, const Rgba& col, int segments = 20);
  /// Flat disc (or ring when inner > 0) in the plane z.
  void AddDisc(const Eigen::Vector2d& c, double radius, double z, const Rgba& col, double inner = 0, int segments = 28);
  /// Flat ribbon of width w [m] along a polyline in the plane z, one colour per point (colours may be empty:
  /// then `col` for all). With dash > 0 [m], drawn as dashes of that length separated by equal gaps.
  void AddRibbon(std::span<const Eigen::Vector2d> pts, double width, double z, const Rgba& col,
                 std::span<const Rgba> colours = {}, double dash = 0);
  /// Straight flat segment of width w [m] in the plane z.
  void AddSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width, double z, const Rgba& col);
  /// A zig-zag coil from a to b in the plane z (the spring between proxy and end-effector).
  void AddSpring(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double amplitude, double width, double z,
                 const Rgba& col, int coils = 8);

 private:
  void Push(const Eigen::Vector3d& p, std::uint32_t c) {
    vertices_.push_back({static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()), c});
  }
  std::vector<Vertex> vertices_;
};

}  // namespace kinhaptics::gui
