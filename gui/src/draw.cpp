// Linkage and grid geometry.
#include "draw.h"

#include <cmath>

namespace kinhaptics::gui {
namespace {

constexpr double kJointRadius = 0.009;
constexpr double kBaseRadius = 0.016;
constexpr double kBaseHeight = kLinkZ + kLinkHeight + 0.004;

void Joint(Mesh& mesh, const Eigen::Vector2d& p, double z_top) {
  mesh.AddCylinder(p, kJointRadius, kLinkZ - 0.001, z_top, kJointColour);
}

void Base(Mesh& mesh, const Eigen::Vector2d& p) {
  mesh.AddCylinder(p, kBaseRadius, -0.004, kBaseHeight, kBaseColour, 24);
}

}  // namespace

void DrawLinkage(Mesh& mesh, const mechanisms::Linkage& l, const Eigen::Vector4d& q, const Eigen::Vector2d& offset,
                 const Rgba& link_colour) {
  const mechanisms::LinkagePoints p = mechanisms::JointPoints(l, q);
  const auto legs = static_cast<std::size_t>(p.legs);
  const Eigen::Vector2d e = offset + p.e;
  for (std::size_t i = 0; i < legs; ++i) Base(mesh, offset + p.base[i]);
  for (std::size_t i = 1; i < legs; ++i)
    mesh.AddBar(offset + p.base[i - 1], offset + p.base[i], 0.006, -0.004, 0.004, kBaseColour);
  for (std::size_t i = 0; i < legs; ++i) {
    mesh.AddBar(offset + p.base[i], offset + p.elbow[i], kLinkWidth, kLinkZ, kLinkHeight, link_colour);
  }
  // The distal links sit on top of the proximal ones at the elbows, like a real stacked linkage.
  for (std::size_t i = 0; i < legs; ++i) {
    mesh.AddBar(offset + p.elbow[i], e, kLinkWidth, kLinkZ + kLinkHeight, kLinkHeight, link_colour);
  }
  for (std::size_t i = 0; i < legs; ++i) Joint(mesh, offset + p.elbow[i], kLinkZ + 2 * kLinkHeight + 0.002);
  Joint(mesh, e, kLinkZ + 2 * kLinkHeight + 0.002);
}

void DrawLinkageGhost(Mesh& mesh, const mechanisms::Linkage& l, const Eigen::Vector4d& q, const Eigen::Vector2d& offset,
                      double width, double z, const Rgba& colour, double e_radius) {
  const mechanisms::LinkSegments links = mechanisms::Links(l, q);
  for (int i = 0; i < links.count; ++i) {
    const mechanisms::LinkSegment& s = links.s[static_cast<std::size_t>(i)];
    mesh.AddSegment(offset + s.a, offset + s.b, width, z, colour);
  }
  mesh.AddDisc(offset + links.s[static_cast<std::size_t>(links.count - 1)].b, e_radius, z, colour);
}

void DrawGrid(Mesh& mesh, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double spacing, double width, double z,
              const Rgba& colour) {
  const double x0 = std::ceil(lo.x() / spacing) * spacing, y0 = std::ceil(lo.y() / spacing) * spacing;
  for (double x = x0; x <= hi.x() + 1e-9; x += spacing) {
    mesh.AddSegment({x, lo.y()}, {x, hi.y()}, width, z, colour);
  }
  for (double y = y0; y <= hi.y() + 1e-9; y += spacing) {
    mesh.AddSegment({lo.x(), y}, {hi.x(), y}, width, z, colour);
  }
}

}  // namespace kinhaptics::gui
