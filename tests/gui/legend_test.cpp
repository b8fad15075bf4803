// Tests the legend table shared by the GUI and the `map` pictures (figures/include/kinhaptics/figures/legend.h)
// and that the GUI draws with it: the cue ramp, and one entry for each layer toggle.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "kinhaptics/figures/legend.h"
#include "mesh.h"

namespace kinhaptics::gui {
namespace {

TEST(LegendTest, KeysAreUnique) {
  std::set<std::string> keys;
  for (const figures::LegendEntry& e : figures::kLegendEntries)
    EXPECT_TRUE(keys.insert(std::string(e.key)).second) << e.key;
}

TEST(LegendTest, EveryLayerToggleHasAnEntry) {
  for (const char* layer : {"reachable", "index", "singular", "aspects", "limits", "ghosts"}) {
    int n = 0;
    for (const figures::LegendEntry& e : figures::kLegendEntries) n += e.layer == layer ? 1 : 0;
    EXPECT_GE(n, 1) << layer;
  }
}

TEST(LegendTest, RampRunsFromRedThroughYellowToGreen) {
  EXPECT_EQ(figures::LegendRampColour(0.0), figures::kRampDanger);
  EXPECT_EQ(figures::LegendRampColour(0.5), figures::kRampMiddle);
  EXPECT_EQ(figures::LegendRampColour(1.0), figures::kRampSafe);
  EXPECT_EQ(figures::LegendRampColour(-2.0), figures::kRampDanger);
  EXPECT_EQ(figures::LegendRampColour(std::nan("")), figures::kRampDanger);  // non-finite reads as danger
  const figures::LegendRgb q = figures::LegendRampColour(0.25);
  EXPECT_EQ(q.r, 230);
  EXPECT_GT(q.g, figures::kRampDanger.g);
  EXPECT_LT(q.g, figures::kRampMiddle.g);
}

TEST(LegendTest, GuiCueColourIsTheLegendRamp) {
  // The cursor, the trajectory and the index map all colour through DefinerColour: the same 8-bit values.
  for (double d = 0; d <= 1.0; d += 0.05) {
    const figures::LegendRgb want = figures::LegendRampColour(d);
    const std::uint32_t packed = Pack(DefinerColour(d));
    EXPECT_EQ(packed & 0xff, want.r) << d;
    EXPECT_EQ((packed >> 8) & 0xff, want.g) << d;
    EXPECT_EQ((packed >> 16) & 0xff, want.b) << d;
  }
}

}  // namespace
}  // namespace kinhaptics::gui
