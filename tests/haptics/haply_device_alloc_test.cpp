// Tests haply_device.cpp's promise that the servo tick with the Haply allocates nothing: this binary replaces
// the global operator new and counts, process-wide, while a servo loop ticks on the Haply against the
// stand-in board (which allocates nothing while it runs) for half a second: the loop's thread, the device's
// I/O thread, and the tick run inside that thread (LoopClock::kDeviceScheduler).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "alloc_counter.h"
#include "fake_haply.h"
#include "haply_rig.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::haptics {
namespace {

using kinhaptics::testing::AllocationCount;

long AllocationsWhileTicking(LoopClock clock) {
  testing::FakeHaplyConfig bc;
  bc.hand = {{0.0, {0.0, 0.08}}, {0.4, {0.04, 0.11}}, {0.8, {0.0, 0.08}}, {1.2, {0.04, 0.11}}};
  testing::FakeHaplyBoard board(bc);
  EXPECT_TRUE(board.Start());
  HaplyDevice dev(testing::ParamsFor(board));  // not a stall test (see haply_rig.h)
  EXPECT_TRUE(dev.Open()) << dev.message();
  MouseDevice mouse;
  ServoLoop loop(testing::StylusLoopConfig(dev), ServoDevices{&mouse, nullptr, &dev});
  loop.Start(clock);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // warm-up outside the counted window
  Snapshot s;
  loop.ReadSnapshot(&s);
  const std::uint64_t tick0 = s.tick;
  const std::uint64_t frames0 = dev.frames();
  const long before = AllocationCount();
  // At least 500 ms and 300 ticks and exchanges (a loaded machine takes longer), at most 20 s.
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    loop.ReadSnapshot(&s);
    const auto waited = std::chrono::steady_clock::now() - start;
    if (waited > std::chrono::seconds(20)) break;
    if (waited > std::chrono::milliseconds(500) && s.tick > tick0 + 300 && dev.frames() > frames0 + 300) break;
  }
  const long n = AllocationCount() - before;
  EXPECT_GT(s.tick, tick0 + 300) << "the loop did not tick in the window";
  EXPECT_GT(dev.frames(), frames0 + 300) << "the board was not exchanged with in the window";
  EXPECT_EQ(s.device, DeviceKind::kHaply);
  EXPECT_EQ(dev.error(), DeviceError::kNone) << dev.message();
  loop.Stop();
  return n;
}

TEST(HaplyAllocTest, CountingAllocatorSeesAllocations) {
  const long before = AllocationCount();
  int* volatile p = new int(3);  // volatile: the pair of new and delete may not be elided
  const long allocations = AllocationCount() - before;
  delete p;
  EXPECT_EQ(allocations, 1);
}

TEST(HaplyAllocTest, TickOnItsOwnThreadAndTheExchangesAllocateNothing) {
  EXPECT_EQ(AllocationsWhileTicking(LoopClock::kOwnThread), 0);
}

TEST(HaplyAllocTest, TickInsideTheExchangeAllocatesNothing) {
  EXPECT_EQ(AllocationsWhileTicking(LoopClock::kDeviceScheduler), 0);
}

}  // namespace
}  // namespace kinhaptics::haptics
