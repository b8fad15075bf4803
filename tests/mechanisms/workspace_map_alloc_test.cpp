// Tests that a warmed-up MapBuilder::Recompute (mechanisms/workspace_map.h) allocates nothing: its own
// binary, because it replaces the global operator new to count allocations.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "kinhaptics/mechanisms/workspace_map.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace kinhaptics::mechanisms {
namespace {

constexpr int kGrid = 256;

TEST(WorkspaceMapAllocTest, WarmFiveBarRecomputeAllocatesNothing) {
  FiveBar fb;
  fb.limits[0] = {true, 0.0, kPi};
  MapBuilder builder;
  WorkspaceMap map;
  builder.Recompute(fb, DefaultBox(fb), kGrid, kGrid, &map);
  const long before = g_allocations.load();
  fb.l3 = 0.161;  // a slider moved: same size, other geometry
  builder.Recompute(fb, DefaultBox(fb), kGrid, kGrid, &map);
  fb.l3 = 0.16;
  builder.Recompute(fb, DefaultBox(fb), kGrid, kGrid, &map);
  const long allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_GE(map.aspects.size(), 4u);
}

TEST(WorkspaceMapAllocTest, WarmSerialRecomputeAllocatesNothing) {
  SerialArm arm;
  arm.limits[0] = {true, -kPi / 2, kPi / 2};
  MapBuilder builder;
  WorkspaceMap map;
  builder.Recompute(arm, DefaultBox(arm), kGrid, kGrid, &map);
  const long before = g_allocations.load();
  arm.l2 = 0.14;
  builder.Recompute(arm, DefaultBox(arm), kGrid, kGrid, &map);
  const long allocations = g_allocations.load() - before;
  EXPECT_EQ(allocations, 0);
  EXPECT_EQ(map.aspects.size(), 2u);
}

}  // namespace
}  // namespace kinhaptics::mechanisms
