// Triangle builders for bars, cylinders, discs, ribbons and springs; shading baked into colours.
#include "mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace kinhaptics::gui {
namespace {

constexpr double kTwoPi = 6.283185307179586;

Rgba Shade(const Rgba& c, const Eigen::Vector3d& normal) { return Shaded(c, normal); }

}  // namespace

// Lambert shading with one light from above, front-left; ambient keeps the sides readable.
Rgba Shaded(const Rgba& c, const Eigen::Vector3d& normal) {
  static const Eigen::Vector3d kLight = Eigen::Vector3d(-0.35, -0.5, 0.8).normalized();
  const double lambert = std::max(0.0, normal.normalized().dot(kLight));
  const float k = static_cast<float>(0.45 + 0.55 * lambert);
  return {c.r * k, c.g * k, c.b * k, c.a};
}

std::uint32_t Pack(const Rgba& c) {
  auto byte = [](float v) { return static_cast<std::uint32_t>(std::clamp(v, 0.f, 1.f) * 255.f + 0.5f); };
  return byte(c.r) | (byte(c.g) << 8) | (byte(c.b) << 16) | (byte(c.a) << 24);
}

Rgba DefinerColour(double definer, float alpha) {
  // The legend's ramp (scenes/legend.h), shared with the `map` pictures: d = 0 red, 0.5 yellow, 1 green.
  return FromLegend(figures::LegendRampColour(definer), alpha);
}

Rgba FromLegend(const figures::LegendRgb& c, float alpha) {
  return {static_cast<float>(c.r) / 255.f, static_cast<float>(c.g) / 255.f, static_cast<float>(c.b) / 255.f, alpha};
}

void Mesh::AddTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, const Rgba& col) {
  const std::uint32_t packed = Pack(col);
  Push(a, packed);
  Push(b, packed);
  Push(c, packed);
}

void Mesh::AddQuad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                   const Eigen::Vector3d& d, const Rgba& col) {
  AddTriangle(a, b, c, col);
  AddTriangle(a, c, d, col);
}

void Mesh::AddBar(const Eigen::Vector2d& p0, const Eigen::Vector2d& p1, double width, double z0, double height,
                  const Rgba& col) {
  const Eigen::Vector2d axis = p1 - p0;
  const double len = axis.norm();
  if (len < 1e-9) return;
  const Eigen::Vector2d u = axis / len;
  const Eigen::Vector2d n(-u.y() * width / 2, u.x() * width / 2);
  const double z1 = z0 + height;
  const Eigen::Vector2d c[4] = {p0 - n, p1 - n, p1 + n, p0 + n};
  AddQuad(At(c[0], z1), At(c[1], z1), At(c[2], z1), At(c[3], z1), Shade(col, {0, 0, 1}));
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d& a = c[i];
    const Eigen::Vector2d& b = c[(i + 1) % 4];
    const Eigen::Vector2d e = b - a;
    AddQuad(At(a, z0), At(b, z0), At(b, z1), At(a, z1), Shade(col, {e.y(), -e.x(), 0}));
  }
}

void Mesh::AddCylinder(const Eigen::Vector2d& c, double radius, double z0, double z1, const Rgba& col, int segments) {
  const Rgba top = Shade(col, {0, 0, 1});
  for (int i = 0; i < segments; ++i) {
    const double a0 = kTwoPi * i / segments, a1 = kTwoPi * (i + 1) / segments;
    const Eigen::Vector2d d0(std::cos(a0), std::sin(a0)), d1(std::cos(a1), std::sin(a1));
    const Eigen::Vector2d q0 = c + radius * d0, q1 = c + radius * d1;
    AddTriangle(At(c, z1), At(q0, z1), At(q1, z1), top);
    const Eigen::Vector2d mid = (d0 + d1) / 2;
    AddQuad(At(q0, z0), At(q1, z0), At(q1, z1), At(q0, z1), Shade(col, {mid.x(), mid.y(), 0}));
  }
}

void Mesh::AddDisc(const Eigen::Vector2d& c, double radius, double z, const Rgba& col, double inner, int segments) {
  for (int i = 0; i < segments; ++i) {
    const double a0 = kTwoPi * i / segments, a1 = kTwoPi * (i + 1) / segments;
    const Eigen::Vector2d d0(std::cos(a0), std::sin(a0)), d1(std::cos(a1), std::sin(a1));
    if (inner <= 0) {
      AddTriangle(At(c, z), At(c + radius * d0, z), At(c + radius * d1, z), col);
    } else {
      AddQuad(At(c + inner * d0, z), At(c + radius * d0, z), At(c + radius * d1, z), At(c + inner * d1, z), col);
    }
  }
}

void Mesh::AddSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width, double z, const Rgba& col) {
  const Eigen::Vector2d e = b - a;
  const double len = e.norm();
  if (len < 1e-12) return;
  const Eigen::Vector2d n = Eigen::Vector2d(-e.y(), e.x()) / len * (width / 2);
  AddQuad(At(a - n, z), At(b - n, z), At(b + n, z), At(a + n, z), col);
}

void Mesh::AddRibbon(std::span<const Eigen::Vector2d> pts, double width, double z, const Rgba& col,
                     std::span<const Rgba> colours, double dash) {
  if (pts.size() < 2) return;
  const bool per_point = colours.size() == pts.size();
  double run = 0;  // arc length along the polyline, for dashes
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Eigen::Vector2d& a = pts[i];
    const Eigen::Vector2d& b = pts[i + 1];
    const double len = (b - a).norm();
    const Rgba& c = per_point ? colours[i + 1] : col;
    if (dash <= 0) {
      // Extend by half the width so consecutive segments overlap at the joins.
      const Eigen::Vector2d u = len > 1e-12 ? Eigen::Vector2d((b - a) / len) : Eigen::Vector2d::Zero();
      AddSegment(a - u * width / 2, b + u * width / 2, width, z, c);
    } else {
      double s = 0;
      while (s < len) {
        const double phase = std::fmod(run + s, 2 * dash);
        const double step = std::min(len - s, (phase < dash ? dash : 2 * dash) - phase);
        if (phase < dash) AddSegment(a + (b - a) * (s / len), a + (b - a) * ((s + step) / len), width, z, c);
        s += std::max(step, 1e-9);
      }
    }
    run += len;
  }
}

void Mesh::AddSpring(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double amplitude, double width, double z,
                     const Rgba& col, int coils) {
  const Eigen::Vector2d e = b - a;
  const double len = e.norm();
  if (len < 1e-9) return;
  const Eigen::Vector2d n = Eigen::Vector2d(-e.y(), e.x()) / len * amplitude;
  Eigen::Vector2d prev = a;
  const int points = 2 * coils;
  for (int i = 1; i <= points + 1; ++i) {
    Eigen::Vector2d p = a + e * (static_cast<double>(std::min(i, points)) / points);
    if (i < points) p += (i % 2 == 1 ? n : Eigen::Vector2d(-n));
    if (i == points + 1) p = b;
    AddSegment(prev, p, width, z, col);
    prev = p;
  }
}

}  // namespace kinhaptics::gui
