#pragma once
// The allocation-counting harness of the *_alloc tests: a test binary that links the alloc_counter library
// (tests/common/CMakeLists.txt) gets a replaced global operator new (every form but the aligned ones) that
// counts its calls, process-wide and from every thread. A binary can replace the operators only once, so
// they live in alloc_counter.cpp and a test only reads the count:
//   const long before = AllocationCount();  ...  EXPECT_EQ(AllocationCount() - before, 0);

namespace kinhaptics::testing {

/// Calls of the global operator new in this process so far.
long AllocationCount();

}  // namespace kinhaptics::testing
