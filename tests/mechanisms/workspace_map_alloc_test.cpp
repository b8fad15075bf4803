// Tests that a warmed-up MapBuilder::Recompute (mechanisms/workspace_map.h) allocates nothing: its own
// binary, because it replaces the global operator new to count allocations (tests/common/alloc_counter.h).
#include <gtest/gtest.h>

#include "alloc_counter.h"
#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::mechanisms {
namespace {

using kinhaptics::testing::AllocationCount;

constexpr int kGrid = 256;

TEST(WorkspaceMapAllocTest, WarmFiveBarRecomputeAllocatesNothing) {
  FiveBar fb;
  fb.limits[0] = {true, 0.0, kPi};
  MapBuilder builder;
  WorkspaceMap map;
  builder.Recompute(fb, DefaultBox(fb), kGrid, kGrid, &map);
  const long before = AllocationCount();
  fb.l3 = 0.161;  // a slider moved: same size, other geometry
  builder.Recompute(fb, DefaultBox(fb), kGrid, kGrid, &map);
  fb.l3 = 0.16;
  builder.Recompute(fb, DefaultBox(fb), kGrid, kGrid, &map);
  const long allocations = AllocationCount() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_GE(map.aspects.size(), 4u);
}

TEST(WorkspaceMapAllocTest, WarmSerialRecomputeAllocatesNothing) {
  SerialArm arm;
  arm.limits[0] = {true, -kPi / 2, kPi / 2};
  MapBuilder builder;
  WorkspaceMap map;
  builder.Recompute(arm, DefaultBox(arm), kGrid, kGrid, &map);
  const long before = AllocationCount();
  arm.l2 = 0.14;
  builder.Recompute(arm, DefaultBox(arm), kGrid, kGrid, &map);
  const long allocations = AllocationCount() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(map.aspects.size(), 2u);
}

}  // namespace
}  // namespace kinhaptics::mechanisms
