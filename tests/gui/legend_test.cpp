// Tests the legend table shared by the GUI and the `map` pictures (scenes/include/kinhaptics/scenes/legend.h)
// and that the GUI draws with it: the cue ramp, and one entry for each layer toggle.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "kinhaptics/scenes/legend.h"
#include "mesh.h"

namespace kinhaptics::gui {
namespace {

TEST(LegendTest, KeysAreUnique) {
  std::set<std::string> keys;
  for (const scenes::LegendEntry& e : scenes::kLegendEntries) EXPECT_TRUE(keys.insert(std::string(e.key)).second) << e.key;
}

TEST(LegendTest, EveryLayerToggleHasAnEntry) {
  for (const char* layer : {"reachable", "index", "singular", "aspects", "limits", "ghosts"}) {
    int n = 0;
    for (const scenes::LegendEntry& e : scenes::kLegendEntries) n += e.layer == layer ? 1 : 0;
    EXPECT_GE(n, 1) << layer;
  }
}

TEST(LegendTest, RampRunsFromRedThroughYellowToGreen) {
  EXPECT_EQ(scenes::LegendRampColour(0.0), scenes::kRampDanger);
  EXPECT_EQ(scenes::LegendRampColour(0.5), scenes::kRampMiddle);
  EXPECT_EQ(scenes::LegendRampColour(1.0), scenes::kRampSafe);
  EXPECT_EQ(scenes::LegendRampColour(-2.0), scenes::kRampDanger);
  EXPECT_EQ(scenes::LegendRampColour(std::nan("")), scenes::kRampDanger);  // non-finite reads as danger
  const scenes::LegendRgb q = scenes::LegendRampColour(0.25);
  EXPECT_EQ(q.r, 230);
  EXPECT_GT(q.g, scenes::kRampDanger.g);
  EXPECT_LT(q.g, scenes::kRampMiddle.g);
}

TEST(LegendTest, GuiCueColourIsTheLegendRamp) {
  // The cursor, the trajectory and the index map all colour through DefinerColour: the same 8-bit values.
  for (double d = 0; d <= 1.0; d += 0.05) {
    const scenes::LegendRgb want = scenes::LegendRampColour(d);
    const std::uint32_t packed = Pack(DefinerColour(d));
    EXPECT_EQ(packed & 0xff, want.r) << d;
    EXPECT_EQ((packed >> 8) & 0xff, want.g) << d;
    EXPECT_EQ((packed >> 16) & 0xff, want.b) << d;
  }
}

}  // namespace
}  // namespace kinhaptics::gui
