#pragma once
// Geometry of the scene: the two linkages (links, joints, base) on their plane and the ground grid.
// A mechanism's base frame W is placed in the world at `offset` (world = W + offset, same axes).

#include <Eigen/Core>

#include "kinhaptics/engine/simulation.h"
#include "kinhaptics/mechanisms/linkage.h"
#include "mesh.h"

namespace kinhaptics::gui {

/// Colours of the links' top faces (the screenshot checker looks for them), by mechanisms::Index.
inline constexpr Rgba kSerialLinkColour{0.25f, 0.50f, 0.95f, 1.f};
inline constexpr Rgba kFiveBarLinkColour{0.62f, 0.35f, 0.92f, 1.f};
inline constexpr Rgba kLinkColours[2] = {kSerialLinkColour, kFiveBarLinkColour};
inline constexpr Rgba kJointColour{0.80f, 0.80f, 0.82f, 1.f};
inline constexpr Rgba kBaseColour{0.35f, 0.36f, 0.40f, 1.f};
/// Heights above the plane [m]: links are bars of this size floating just above the map layers.
inline constexpr double kLinkZ = 0.004;
inline constexpr double kLinkHeight = 0.008;
inline constexpr double kLinkWidth = 0.012;

/// The configuration (t1, t2, t3, t4) of a step (serial: t3 = t4 = 0), as mechanisms/linkage.h takes it.
inline Eigen::Vector4d Configuration(const engine::StepOutput& st) {
  return {st.q.x(), st.q.y(), st.theta3, st.theta4};
}

/// Solid linkage at configuration q: the base joints (and, between two, the ground link), the proximal links
/// on the plane, the distal links stacked on them at the elbows, the joints on top.
void DrawLinkage(Mesh& mesh, const mechanisms::Linkage& l, const Eigen::Vector4d& q, const Eigen::Vector2d& offset,
                 const Rgba& link_colour);
/// Flat outline of a linkage (a ghost of another mode or behaviour) in the plane z, with a disc of radius
/// e_radius at E.
void DrawLinkageGhost(Mesh& mesh, const mechanisms::Linkage& l, const Eigen::Vector4d& q, const Eigen::Vector2d& offset,
                      double width, double z, const Rgba& colour, double e_radius);
/// Ground grid lines every `spacing` [m] over [lo, hi], in the plane z.
void DrawGrid(Mesh& mesh, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double spacing, double width, double z,
              const Rgba& colour);

}  // namespace kinhaptics::gui
