// Benchmark: the real-time servo loop on its own thread (absolute deadlines, 1 kHz) with the scripted hand
// on the five-bar in the dynamic behaviour, for N seconds (default 10). Prints the measured rate and the
// period and jitter percentiles kept by the loop. Usage: haptics_rt_loop_bench [seconds].
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>

#include "kinhaptics/haptics/scripted_hand.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kh = kinhaptics;

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  kh::haptics::MouseDevice mouse;
  kh::haptics::ScriptedHand hand;
  kh::haptics::ServoLoopConfig c;
  c.sim.linkage = kinhaptics::mechanisms::DefaultLinkage(kh::engine::MechanismKind::kFiveBar);
  c.sim.behaviour = kh::engine::Behaviour::kDynamic;
  c.start_device = kh::haptics::DeviceKind::kScripted;
  // Measure the loop, not the fallback: a shared 2-core machine preempts now and then, and the safety
  // fallback to the mouse (5 misses in a row by default) would end the scripted run. Overruns are counted.
  c.max_consecutive_overruns = 1 << 30;
  kh::haptics::ServoLoop loop(c, kh::haptics::ServoDevices{&mouse, &hand, nullptr});
  const Eigen::Vector2d e = loop.last().step.p_WE;
  const Eigen::Vector3d p(e.x(), e.y(), 0.0);
  // A long back-and-forth path so that the hand keeps moving for the whole run.
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i < 200; ++i) {
    path.push_back(p);
    path.push_back(p + Eigen::Vector3d(0.03, 0.02, 0));
  }
  hand.SetPath(path);  // set before Start: the hand is then touched only by the loop thread

  const auto t0 = std::chrono::steady_clock::now();
  loop.Start();
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  loop.Stop();
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  kh::haptics::Snapshot s;
  loop.ReadSnapshot(&s);
  // Stop() published a final snapshot with every summary up to date.
  const auto& st = s.stats;
  std::printf("real-time loop, fivebar dynamic, scripted hand, %.1f s\n", elapsed);
  std::printf("ticks %llu  overall rate %.2f Hz  last-second rate %.2f Hz  overruns %llu  device %s  SCHED_FIFO %s\n",
              static_cast<unsigned long long>(st.ticks), static_cast<double>(st.ticks) / elapsed, st.rate_hz,
              static_cast<unsigned long long>(st.overruns), kh::haptics::ToString(s.device).data(),
              st.realtime_priority ? "yes" : "no");
  std::printf("period  p50 %.1f us  p99 %.1f us  p99.9 %.1f us  max %.1f us  mean %.2f us (n %llu)\n",
              st.period.p50 * 1e6, st.period.p99 * 1e6, st.period.p999 * 1e6, st.period.max * 1e6, st.period.mean * 1e6,
              static_cast<unsigned long long>(st.period.count));
  std::printf("jitter  p50 %.1f us  p99 %.1f us  p99.9 %.1f us  max %.1f us\n", st.jitter.p50 * 1e6,
              st.jitter.p99 * 1e6, st.jitter.p999 * 1e6, st.jitter.max * 1e6);
  std::printf("tick    p50 %.1f us  p99 %.1f us  p99.9 %.1f us  max %.1f us\n", st.tick_time.p50 * 1e6,
              st.tick_time.p99 * 1e6, st.tick_time.p999 * 1e6, st.tick_time.max * 1e6);
  return 0;
}
