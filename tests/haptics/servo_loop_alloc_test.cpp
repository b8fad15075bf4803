// Tests servo_loop.cpp's promise that a tick never allocates: this binary replaces the global operator new
// and delete with counting versions and counts during ticks (five-bar and serial, kinematic and dynamic,
// scripted hand and mouse, with commands that do not rebuild (mode changes included), and snapshot reads;
// and the loop's own thread at dt = 1e-5 s, whose wakes run many ticks).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "alloc_counter.h"
#include "kinhaptics/haptics/scripted_hand.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::haptics {
namespace {

using kinhaptics::testing::AllocationCount;

// Allocations during `ticks` ticks of a loop on `kind` in `behaviour`, driven by the scripted hand around a
// small square about the start pose (or by the mouse), with non-rebuilding commands mixed in.
// compare: the compare ghost runs too (built before the counted window; a mode change re-syncs it).
long AllocationsDuringTicks(engine::MechanismKind kind, engine::Behaviour behaviour, DeviceKind device,
                            bool compare = false) {
  engine::SimulationParams p;
  p.linkage = kinhaptics::mechanisms::DefaultLinkage(kind);
  p.behaviour = behaviour;
  MouseDevice mouse;
  ScriptedHand hand;
  ServoLoopConfig c;
  c.sim = p;
  c.start_device = device;
  ServoLoop loop(c, ServoDevices{&mouse, &hand, nullptr});
  const Eigen::Vector2d e = loop.last().step.p_WE;
  const Eigen::Vector3d e3(e.x(), e.y(), 0);
  hand.SetPath({e3, e3 + Eigen::Vector3d(0.02, 0, 0), e3 + Eigen::Vector3d(0.02, 0.02, 0), e3});
  mouse.SetCursor(e, true);
  Snapshot snapshot;
  if (compare) loop.Send(Command::SetCompare(true));
  loop.RunTicks(200);  // warm-up: first-touch paths outside the counted window
  const long before = AllocationCount();
  for (int i = 0; i < 2000; ++i) {
    if (i == 500) loop.Send(Command::SetForceFeedback(false));
    if (i == 900) loop.Send(Command::SetForceFeedback(true));
    if (i == 1300) loop.Send(Command::SetMapping(device, WorkspaceMapping{}));
    if (i == 1500) loop.Send(Command::ResetStats());
    if (i == 1700) {
      engine::Mode other = loop.last().step.mode;
      other.posture = -other.posture;
      other.working.s2 = -other.working.s2;
      loop.Send(Command::SetMode(other));  // a posture / working-mode change (may be refused: no matter)
    }
    mouse.SetCursor(e + Eigen::Vector2d(1e-5 * (i % 100), 0.0), true);
    loop.Tick();
    loop.ReadSnapshot(&snapshot);
  }
  const long allocations = AllocationCount() - before;
  if (compare && !loop.last().compare) return -1;  // the ghost did not run
  return allocations;
}

TEST(ServoLoopAllocTest, CountingAllocatorSeesAllocations) {
  const long before = AllocationCount();
  int* volatile p = new int(3);  // volatile: the pair of new and delete may not be elided
  const long allocations = AllocationCount() - before;
  delete p;
  EXPECT_EQ(allocations, 1);  // the instrument works
}

TEST(ServoLoopAllocTest, FiveBarDynamicScriptedTickAllocatesNothing) {
  EXPECT_EQ(AllocationsDuringTicks(engine::MechanismKind::kFiveBar, engine::Behaviour::kDynamic, DeviceKind::kScripted),
            0);
}

TEST(ServoLoopAllocTest, FiveBarKinematicScriptedTickAllocatesNothing) {
  EXPECT_EQ(
      AllocationsDuringTicks(engine::MechanismKind::kFiveBar, engine::Behaviour::kKinematic, DeviceKind::kScripted), 0);
}

TEST(ServoLoopAllocTest, SerialDynamicMouseTickAllocatesNothing) {
  EXPECT_EQ(AllocationsDuringTicks(engine::MechanismKind::kSerial, engine::Behaviour::kDynamic, DeviceKind::kMouse), 0);
}

TEST(ServoLoopAllocTest, SerialKinematicScriptedTickAllocatesNothing) {
  EXPECT_EQ(
      AllocationsDuringTicks(engine::MechanismKind::kSerial, engine::Behaviour::kKinematic, DeviceKind::kScripted), 0);
}

TEST(ServoLoopAllocTest, CompareGhostTickAllocatesNothing) {
  for (engine::MechanismKind k : {engine::MechanismKind::kSerial, engine::MechanismKind::kFiveBar}) {
    for (engine::Behaviour b : {engine::Behaviour::kKinematic, engine::Behaviour::kDynamic}) {
      EXPECT_EQ(AllocationsDuringTicks(k, b, DeviceKind::kScripted, true), 0);
    }
  }
}

// The loop on its own thread at dt = 1e-5 s: each wake runs up to 100 ticks and publishes once; nothing in a
// wake allocates (the test's thread only sleeps and reads snapshots while counting).
TEST(ServoLoopAllocTest, ThreadedWakesOfManyTicksAllocateNothing) {
  for (engine::MechanismKind k : {engine::MechanismKind::kSerial, engine::MechanismKind::kFiveBar}) {
    engine::SimulationParams p;
    p.linkage = kinhaptics::mechanisms::DefaultLinkage(k);
    p.behaviour = engine::Behaviour::kDynamic;
    p.dt = 1e-5;
    MouseDevice mouse;
    ServoLoopConfig c;
    c.sim = p;
    c.period = p.dt;
    c.tick_trace = true;
    ServoLoop loop(c, ServoDevices{&mouse, nullptr, nullptr});
    mouse.SetCursor(loop.last().step.p_WE, true);
    loop.Start();
    Snapshot snapshot;
    TickSample sample;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // warm-up outside the counted window
    while (loop.ReadTickSample(&sample)) {
    }
    const long before = AllocationCount();
    for (int i = 0; i < 30; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      loop.ReadSnapshot(&snapshot);
      while (loop.ReadTickSample(&sample)) {
      }
    }
    const long allocations = AllocationCount() - before;
    loop.Stop();
    EXPECT_EQ(allocations, 0) << engine::ToString(k);
    EXPECT_GT(snapshot.stats.wakes, 50u);
    EXPECT_GT(snapshot.stats.ticks, 2 * snapshot.stats.wakes);  // wakes of many ticks were counted
  }
}

}  // namespace
}  // namespace kinhaptics::haptics
