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

void DrawSerialArm(Mesh& mesh, const mechanisms::SerialArm& arm, const Eigen::Vector2d& q,
                   const Eigen::Vector2d& offset, const Rgba& link_colour) {
  const Eigen::Vector2d s = offset + mechanisms::ElbowPosition(arm, q);
  const Eigen::Vector2d e = offset + mechanisms::EndEffectorPosition(arm, q);
  Base(mesh, offset);
  mesh.AddBar(offset, s, kLinkWidth, kLinkZ, kLinkHeight, link_colour);
  // Link 2 sits on top of link 1 at the elbow, like a real stacked arm.
  mesh.AddBar(s, e, kLinkWidth, kLinkZ + kLinkHeight, kLinkHeight, link_colour);
  Joint(mesh, s, kLinkZ + 2 * kLinkHeight + 0.002);
  Joint(mesh, e, kLinkZ + 2 * kLinkHeight + 0.002);
}

void DrawFiveBar(Mesh& mesh, const mechanisms::FiveBar& fb, const mechanisms::FiveBarConfig& c,
                 const Eigen::Vector2d& offset, const Rgba& link_colour) {
  const Eigen::Vector2d a1 = offset, a2 = offset + Eigen::Vector2d(fb.l0, 0);
  const Eigen::Vector2d b1 = offset + mechanisms::ElbowB1(fb, c.theta1);
  const Eigen::Vector2d b2 = offset + mechanisms::ElbowB2(fb, c.theta2);
  const Eigen::Vector2d e = offset + mechanisms::EndEffectorPosition(fb, c);
  Base(mesh, a1);
  Base(mesh, a2);
  mesh.AddBar(a1, a2, 0.006, -0.004, 0.004, kBaseColour);
  mesh.AddBar(a1, b1, kLinkWidth, kLinkZ, kLinkHeight, link_colour);
  mesh.AddBar(a2, b2, kLinkWidth, kLinkZ, kLinkHeight, link_colour);
  mesh.AddBar(b1, e, kLinkWidth, kLinkZ + kLinkHeight, kLinkHeight, link_colour);
  mesh.AddBar(b2, e, kLinkWidth, kLinkZ + kLinkHeight, kLinkHeight, link_colour);
  Joint(mesh, b1, kLinkZ + 2 * kLinkHeight + 0.002);
  Joint(mesh, b2, kLinkZ + 2 * kLinkHeight + 0.002);
  Joint(mesh, e, kLinkZ + 2 * kLinkHeight + 0.002);
}

void DrawFiveBarGhost(Mesh& mesh, const mechanisms::FiveBar& fb, const mechanisms::FiveBarConfig& c,
                      const Eigen::Vector2d& offset, double width, double z, const Rgba& colour) {
  const Eigen::Vector2d a1 = offset, a2 = offset + Eigen::Vector2d(fb.l0, 0);
  const Eigen::Vector2d b1 = offset + mechanisms::ElbowB1(fb, c.theta1);
  const Eigen::Vector2d b2 = offset + mechanisms::ElbowB2(fb, c.theta2);
  const Eigen::Vector2d e = offset + mechanisms::EndEffectorPosition(fb, c);
  mesh.AddSegment(a1, b1, width, z, colour);
  mesh.AddSegment(a2, b2, width, z, colour);
  mesh.AddSegment(b1, e, width, z, colour);
  mesh.AddSegment(b2, e, width, z, colour);
  mesh.AddDisc(e, 2 * width, z, colour);
}

void DrawGrid(Mesh& mesh, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double spacing, double width,
              double z, const Rgba& colour) {
  const double x0 = std::ceil(lo.x() / spacing) * spacing, y0 = std::ceil(lo.y() / spacing) * spacing;
  for (double x = x0; x <= hi.x() + 1e-9; x += spacing) {
    mesh.AddSegment({x, lo.y()}, {x, hi.y()}, width, z, colour);
  }
  for (double y = y0; y <= hi.y() + 1e-9; y += spacing) {
    mesh.AddSegment({lo.x(), y}, {hi.x(), y}, width, z, colour);
  }
}

}  // namespace kinhaptics::gui
