// For haply_strict_test.cpp: opens the Haply on argv[1] (the stand-in board's port), asks for a force, and
// waits to be told to end (SIGINT / SIGTERM) with the exit guard installed, as the program's mains have it.
#include <chrono>
#include <cstdio>
#include <thread>

#include "kinhaptics/haptics/exit_guard.h"
#include "kinhaptics/haptics/haply_device.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  kinhaptics::haptics::InstallStopSignals();
  kinhaptics::haptics::HaplyParams p;
  p.port = argv[1];
  p.setup = kinhaptics::haptics::HaplySetup::kHandleParked;
  p.stall_timeout = 2.0;
  p.answer_timeout = 0.05;
  kinhaptics::haptics::HaplyDevice dev(p);
  if (!dev.Open()) {
    std::fprintf(stderr, "haply_exit_child: %s\n", dev.message().c_str());
    return 1;
  }
  for (;;) {
    dev.WriteForce(Eigen::Vector3d(0.4, 0.3, 0.0));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}
