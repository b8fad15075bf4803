// Tests gui/src/mesh.cpp: the cue colour scale and the triangle builders' counts and extents.
#include "mesh.h"

#include <gtest/gtest.h>

#include <vector>

namespace kinhaptics::gui {
namespace {

TEST(MeshTest, DefinerColourRunsFromRedToGreen) {
  const Rgba safe = DefinerColour(1.0), danger = DefinerColour(0.0), mid = DefinerColour(0.5);
  EXPECT_GT(safe.g, 0.8f);
  EXPECT_LT(safe.r, 0.2f);
  EXPECT_GT(danger.r, 0.8f);
  EXPECT_LT(danger.g, 0.1f);
  EXPECT_GT(mid.r, 0.8f);  // yellow in the middle
  EXPECT_GT(mid.g, 0.8f);
  // Out of range and non-finite definers are clamped; NaN reads as dangerous.
  EXPECT_FLOAT_EQ(DefinerColour(2.0).g, safe.g);
  EXPECT_FLOAT_EQ(DefinerColour(std::nan("")).r, danger.r);
}

TEST(MeshTest, PackIsRgbaLittleEndian) { EXPECT_EQ(Pack({1, 0, 0, 1}), 0xFF0000FFu); }

TEST(MeshTest, BarHasTopAndFourSides) {
  Mesh m;
  m.AddBar({0, 0}, {1, 0}, 0.1, 0, 0.05, {});
  EXPECT_EQ(m.triangle_count(), 10u);
  for (const Vertex& v : m.vertices()) {
    EXPECT_GE(v.x, -0.001f);
    EXPECT_LE(v.x, 1.001f);
    EXPECT_LE(std::abs(v.y), 0.0501f);
  }
}

TEST(MeshTest, DashedRibbonDrawsAboutHalfTheLength) {
  Mesh solid, dashed;
  const std::vector<Eigen::Vector2d> line{{0, 0}, {1, 0}};
  solid.AddRibbon(line, 0.01, 0, {});
  dashed.AddRibbon(line, 0.01, 0, {}, {}, 0.1);
  EXPECT_EQ(solid.triangle_count(), 2u);
  EXPECT_EQ(dashed.triangle_count(), 10u);  // five dashes of 0.1 over 1 m
}

TEST(MeshTest, DegenerateInputsAddNothing) {
  Mesh m;
  m.AddBar({0, 0}, {0, 0}, 0.1, 0, 0.1, {});
  m.AddSegment({1, 1}, {1, 1}, 0.1, 0, {});
  m.AddRibbon(std::vector<Eigen::Vector2d>{{0, 0}}, 0.1, 0, {});
  m.AddSpring({0, 0}, {0, 0}, 0.1, 0.01, 0, {});
  EXPECT_EQ(m.triangle_count(), 0u);
}

}  // namespace
}  // namespace kinhaptics::gui
