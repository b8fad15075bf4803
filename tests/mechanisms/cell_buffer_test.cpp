// The map's cell buffers (cell_buffer.h): values as a std::vector keeps them, large buffers in 2 MiB pages where
// the kernel offers transparent huge pages, each starting in another cache set.
#include "kinhaptics/mechanisms/cell_buffer.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cstdint>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "kinhaptics/mechanisms/workspace_map.h"

namespace kinhaptics::mechanisms {
namespace {

constexpr std::size_t kMiB = std::size_t{1} << 20;

long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// The kernel's transparent-huge-page mode: "always", "madvise" or "never" (the bracketed word).
std::string ThpMode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string line;
  std::getline(in, line);
  const auto open = line.find('['), close = line.find(']');
  return open == std::string::npos || close == std::string::npos ? "" : line.substr(open + 1, close - open - 1);
}

TEST(CellBufferTest, CellVectorKeepsValuesAsAVectorDoes) {
  for (const std::size_t n : {std::size_t{10}, 3 * kMiB / sizeof(float)}) {  // operator new, then huge pages
    CellVector<float> v(n, 0.5f);
    v[n - 1] = 2.0f;
    v.resize(n + 100, -1.0f);  // grows: the values move to the new buffer
    ASSERT_EQ(v.size(), n + 100);
    EXPECT_EQ(v[0], 0.5f);
    EXPECT_EQ(v[n - 1], 2.0f);
    EXPECT_EQ(v[n + 99], -1.0f);
    const CellVector<float> copy = v;
    EXPECT_EQ(copy, v);
    CellVector<float> moved = std::move(v);
    EXPECT_EQ(moved, copy);
  }
}

// A large buffer starts on a cache line of its own huge page's first 32 KiB, and consecutive buffers start in
// different cache sets: cell k of every field of a map is not in one set.
TEST(CellBufferTest, LargeBuffersStartOnCacheLinesInDifferentSets) {
  const CellVector<std::uint8_t> a(kMiB), b(kMiB);
  const CellBuffer<std::uint32_t> c(5 * kMiB / 4);
  std::vector<std::uintptr_t> set_offsets;
  for (const std::uintptr_t at :
       {reinterpret_cast<std::uintptr_t>(a.data()), reinterpret_cast<std::uintptr_t>(b.data()),
        reinterpret_cast<std::uintptr_t>(c.data())}) {
    EXPECT_EQ(at % 64, 0u);
    EXPECT_LT(at % (2 * kMiB), 32 * 1024u);
    set_offsets.push_back(at % 4096);
  }
  EXPECT_NE(set_offsets[0], set_offsets[1]);
  EXPECT_NE(set_offsets[1], set_offsets[2]);
  EXPECT_NE(set_offsets[0], set_offsets[2]);
}

TEST(CellBufferTest, CellBufferMovesItsCellsAndLeavesItsSourceEmpty) {
  CellBuffer<std::uint32_t> a(3 * kMiB / 4);
  a.data()[0] = 7;
  a.data()[a.size() - 1] = 9;
  std::uint32_t* const at = a.data();
  CellBuffer<std::uint32_t> b(std::move(a));
  EXPECT_EQ(a.data(), nullptr);  // NOLINT(bugprone-use-after-move): a moved-from buffer is empty
  EXPECT_EQ(a.size(), 0u);
  EXPECT_EQ(b.data(), at);
  EXPECT_EQ(b.data()[0], 7u);
  EXPECT_EQ(b.data()[b.size() - 1], 9u);
  CellBuffer<std::uint32_t> c(16);
  c = std::move(b);  // c's own 16 cells are returned
  EXPECT_EQ(c.data(), at);
  EXPECT_EQ(c.size(), 3 * kMiB / 4);
}

// The reason for the allocator: the first touch of a 64 MiB buffer costs a small fraction of the 16,384
// faults of 4 KiB pages (32 faults when every 2 MiB page is granted; the kernel may fall back to 4 KiB pages
// where it finds no free 2 MiB page, so the bound leaves room for that on a quarter of them).
TEST(CellBufferTest, ALargeBufferIsFaultedInHugePages) {
  const std::string mode = ThpMode();
  if (mode != "always" && mode != "madvise") GTEST_SKIP() << "transparent huge pages: '" << mode << "'";
  const std::size_t bytes = 64 * kMiB;
  CellBuffer<std::uint8_t> buffer(bytes);
  const long before = MinorFaults();
  for (std::size_t k = 0; k < bytes; k += 4096) buffer.data()[k] = 1;
  const long faults = MinorFaults() - before;
  RecordProperty("faults", std::to_string(faults));
  EXPECT_LT(faults, static_cast<long>(bytes / 4096 / 4)) << faults << " faults for 64 MiB";
  EXPECT_GE(faults, 1);
}

// A fresh 1024 x 1024 map's fields are in such buffers: its cells cost few faults.
TEST(CellBufferTest, AFreshLargeMapTakesFewPageFaults) {
  const std::string mode = ThpMode();
  if (mode != "always" && mode != "madvise") GTEST_SKIP() << "transparent huge pages: '" << mode << "'";
  const FiveBar fb;
  const long before = MinorFaults();
  const WorkspaceMap map = ComputeMap(fb, DefaultBox(fb), 1024, 1024);
  const long faults = MinorFaults() - before;
  RecordProperty("faults", std::to_string(faults));
  ASSERT_EQ(map.Cells(), 1024 * 1024);
  // Its per-cell fields alone are 4 modes x 18 bytes + 5 bytes a cell, 77 MiB: 19,700 faults in 4 KiB pages.
  EXPECT_LT(faults, 6000) << faults << " faults";
}

}  // namespace
}  // namespace kinhaptics::mechanisms
