#pragma once
// Shared by the Haply tests (haply_device_test.cpp, haply_device_alloc_test.cpp): the device's parameters
// against the stand-in board, and the configuration of a servo loop with the Haply in the force-device slot.
#include "fake_haply.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::testing {

// Time-outs of the tests that are not about stalls [s]: a test machine shared with parallel builds starves a
// thread for a few hundred ms at times.
constexpr double kLoadedMachineStall = 1.0;
constexpr double kLoadedMachineAnswer = 0.05;

/// The Haply on the board's port, with time-outs for a loaded machine and many stale reads allowed.
inline haptics::HaplyParams ParamsFor(const FakeHaplyBoard& board) {
  haptics::HaplyParams p;
  p.port = board.port();
  p.stall_timeout = kLoadedMachineStall;
  p.answer_timeout = kLoadedMachineAnswer;
  p.stale_reads = 1000;
  return p;
}

/// A five-bar servo loop that starts on the stylus (dev, opened), its workspace fitted to dev's.
inline haptics::ServoLoopConfig StylusLoopConfig(const haptics::HaplyDevice& dev) {
  haptics::ServoLoopConfig cfg;
  cfg.sim.linkage = kinhaptics::mechanisms::DefaultLinkage(engine::MechanismKind::kFiveBar);
  cfg.stylus_mapping = haptics::FitStylusMapping({-0.1, 0.0}, {0.2, 0.3}, dev.info());
  cfg.start_device = haptics::DeviceKind::kStylus;
  // Not a stall test: a test machine shared with parallel builds starves threads for a few hundred ms.
  cfg.scheduler_stall_timeout = kLoadedMachineStall;
  return cfg;
}

}  // namespace kinhaptics::testing
