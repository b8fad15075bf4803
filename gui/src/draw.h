#pragma once
// Geometry of the scene: the two linkages (links, joints, base) on their plane and the ground grid.
// A mechanism's base frame W is placed in the world at `offset` (world = W + offset, same axes).

#include <Eigen/Core>

#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "mesh.h"

namespace kinhaptics::gui {

/// Colours of the links' top faces (the screenshot checker looks for them).
inline constexpr Rgba kSerialLinkColour{0.25f, 0.50f, 0.95f, 1.f};
inline constexpr Rgba kFiveBarLinkColour{0.62f, 0.35f, 0.92f, 1.f};
inline constexpr Rgba kJointColour{0.80f, 0.80f, 0.82f, 1.f};
inline constexpr Rgba kBaseColour{0.35f, 0.36f, 0.40f, 1.f};
/// Heights above the plane [m]: links are bars of this size floating just above the map layers.
inline constexpr double kLinkZ = 0.004;
inline constexpr double kLinkHeight = 0.008;
inline constexpr double kLinkWidth = 0.012;

/// Solid serial arm at joint angles q [rad].
void DrawSerialArm(Mesh& mesh, const mechanisms::SerialArm& arm, const Eigen::Vector2d& q,
                   const Eigen::Vector2d& offset, const Rgba& link_colour);
/// Solid five-bar in configuration c.
void DrawFiveBar(Mesh& mesh, const mechanisms::FiveBar& fb, const mechanisms::FiveBarConfig& c,
                 const Eigen::Vector2d& offset, const Rgba& link_colour);
/// Flat outline of a five-bar (a ghost of another mode) in the plane z.
void DrawFiveBarGhost(Mesh& mesh, const mechanisms::FiveBar& fb, const mechanisms::FiveBarConfig& c,
                      const Eigen::Vector2d& offset, double width, double z, const Rgba& colour);
/// Ground grid lines every `spacing` [m] over [lo, hi], in the plane z.
void DrawGrid(Mesh& mesh, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double spacing, double width,
              double z, const Rgba& colour);

}  // namespace kinhaptics::gui
