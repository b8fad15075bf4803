// Tests haply_device.cpp's promise that the servo tick with the Haply allocates nothing: this binary replaces
// the global operator new and counts, process-wide, while a servo loop ticks on the Haply against the
// stand-in board (which allocates nothing while it runs) for half a second: the loop's thread, the device's
// I/O thread, and the tick run inside that thread (LoopClock::kDeviceScheduler).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <new>
#include <thread>

#include "fake_haply.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};

void* CountedAlloc(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t n) { return CountedAlloc(n); }
void* operator new[](std::size_t n) { return CountedAlloc(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace kinhaptics::haptics {
namespace {

constexpr double kLoadedMachineStall = 1.0;  // [s]

long AllocationsWhileTicking(LoopClock clock) {
  testing::FakeHaplyConfig bc;
  bc.hand = {{0.0, {0.0, 0.08}}, {0.4, {0.04, 0.11}}, {0.8, {0.0, 0.08}}, {1.2, {0.04, 0.11}}};
  testing::FakeHaplyBoard board(bc);
  EXPECT_TRUE(board.Start());
  HaplyParams hp;
  hp.port = board.port();
  hp.stall_timeout = kLoadedMachineStall;  // not a stall test (see haply_device_test.cpp)
  hp.answer_timeout = 0.05;
  hp.stale_reads = 1000;
  HaplyDevice dev(hp);
  EXPECT_TRUE(dev.Open()) << dev.message();
  MouseDevice mouse;
  ServoLoopConfig cfg;
  cfg.sim.kind = engine::MechanismKind::kFiveBar;
  cfg.stylus_mapping = FitStylusMapping({-0.1, 0.0}, {0.2, 0.3}, dev.info());
  cfg.start_device = DeviceKind::kStylus;
  // Not a stall test: a test machine shared with parallel builds starves threads for a few hundred ms.
  cfg.scheduler_stall_timeout = kLoadedMachineStall;
  ServoLoop loop(cfg, ServoDevices{&mouse, nullptr, &dev});
  loop.Start(clock);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // warm-up outside the counted window
  Snapshot s;
  loop.ReadSnapshot(&s);
  const std::uint64_t tick0 = s.tick;
  const std::uint64_t frames0 = dev.frames();
  g_allocations = 0;
  g_counting = true;
  // At least 500 ms and 300 ticks and exchanges (a loaded machine takes longer), at most 20 s.
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    loop.ReadSnapshot(&s);
    const auto waited = std::chrono::steady_clock::now() - start;
    if (waited > std::chrono::seconds(20)) break;
    if (waited > std::chrono::milliseconds(500) && s.tick > tick0 + 300 && dev.frames() > frames0 + 300) break;
  }
  g_counting = false;
  const long n = g_allocations.load();
  EXPECT_GT(s.tick, tick0 + 300) << "the loop did not tick in the window";
  EXPECT_GT(dev.frames(), frames0 + 300) << "the board was not exchanged with in the window";
  EXPECT_EQ(s.device, DeviceKind::kHaply);
  EXPECT_EQ(dev.error(), DeviceError::kNone) << dev.message();
  loop.Stop();
  return n;
}

TEST(HaplyAllocTest, CountingAllocatorSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  auto* p = new int(3);
  g_counting = false;
  delete p;
  EXPECT_EQ(g_allocations.load(), 1);
}

TEST(HaplyAllocTest, TickOnItsOwnThreadAndTheExchangesAllocateNothing) {
  EXPECT_EQ(AllocationsWhileTicking(LoopClock::kOwnThread), 0);
}

TEST(HaplyAllocTest, TickInsideTheExchangeAllocatesNothing) {
  EXPECT_EQ(AllocationsWhileTicking(LoopClock::kDeviceScheduler), 0);
}

}  // namespace
}  // namespace kinhaptics::haptics
