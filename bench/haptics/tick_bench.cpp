// Benchmark: one whole servo tick (read device -> coupled step -> safety -> write) with the scripted hand
// on the five-bar in the dynamic behaviour, and with the compare ghost (a second simulation in the other
// behaviour, same proxy). Records every tick's duration and prints percentiles, then runs the same tick
// under Google Benchmark. Then the tick with the Haply serial device (the stand-in board on a
// pseudo-terminal): the servo tick run inside the device's I/O thread for a few seconds, each exchange's
// time split into the wait for the board's answer and the rest (write, read, decode, kinematics, the tick).
// Usage: haptics_tick_bench [ticks] [benchmark flags]; KINHAPTICS_BENCH_HAPLY_SECONDS (default 10).
#include <benchmark/benchmark.h>

#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <thread>
#include <vector>

#include "fake_haply.h"
#include "kinhaptics/haptics/haply_device.h"
#include "kinhaptics/haptics/scripted_hand.h"
#include "kinhaptics/haptics/servo_loop.h"

namespace kh = kinhaptics;

namespace {

struct Rig {
  kh::haptics::MouseDevice mouse;
  kh::haptics::ScriptedHand hand;
  std::unique_ptr<kh::haptics::ServoLoop> loop;
  Eigen::Vector3d centre;
  explicit Rig(kh::engine::MechanismKind kind, kh::engine::Behaviour behaviour, bool compare = false) {
    kh::haptics::ServoLoopConfig c;
    c.sim.linkage = kinhaptics::mechanisms::DefaultLinkage(kind);
    c.sim.behaviour = behaviour;
    c.start_device = kh::haptics::DeviceKind::kScripted;
    loop = std::make_unique<kh::haptics::ServoLoop>(c, kh::haptics::ServoDevices{&mouse, &hand, nullptr});
    const Eigen::Vector2d e = loop->last().step.p_WE;
    centre = {e.x(), e.y(), 0.0};
    if (compare) loop->Send(kh::haptics::Command::SetCompare(true));  // built on the next tick (warm-up)
    Restart();
  }
  // A closed 3 cm square around the start pose, walked again and again.
  void Restart() {
    hand.SetPath({centre, centre + Eigen::Vector3d(0.03, 0, 0), centre + Eigen::Vector3d(0.03, 0.03, 0),
                  centre + Eigen::Vector3d(0, 0.03, 0), centre});
  }
  void Tick() {
    if (hand.done()) Restart();
    loop->Tick();
  }
};

double Percentile(std::vector<double> v, double q) {
  const auto k = static_cast<std::size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double ThreadCpuMicros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

// Wall-clock durations (what a deadline sees, preemption included) and, in a second pass, this thread's
// CPU time per tick (the tick's own cost; a 2-core machine shared with other work preempts the first).
void Report(const char* name, kh::engine::MechanismKind kind, kh::engine::Behaviour behaviour, int ticks,
            bool compare = false) {
  Rig rig(kind, behaviour, compare);
  for (int i = 0; i < 2000; ++i) rig.Tick();  // warm-up
  std::vector<double> wall(static_cast<std::size_t>(ticks)), cpu(static_cast<std::size_t>(ticks));
  for (int i = 0; i < ticks; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    rig.Tick();
    const auto t1 = std::chrono::steady_clock::now();
    wall[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  for (int i = 0; i < ticks; ++i) {
    const double c0 = ThreadCpuMicros();
    rig.Tick();
    cpu[static_cast<std::size_t>(i)] = ThreadCpuMicros() - c0;
  }
  for (const auto* v : {&wall, &cpu}) {
    std::printf("%-28s %-4s ticks %7d  median %7.2f us  p99 %7.2f us  p99.9 %7.2f us  max %8.2f us  engaged %d\n", name,
                v == &wall ? "wall" : "cpu", ticks, Percentile(*v, 0.5), Percentile(*v, 0.99), Percentile(*v, 0.999),
                *std::max_element(v->begin(), v->end()), rig.loop->last().engaged ? 1 : 0);
  }
  if (compare && !rig.loop->last().compare) std::printf("%-28s the compare ghost did not run\n", name);
}

// The same tick at the servo cadence: one per millisecond on absolute deadlines, the thread asleep in between
// (clock_nanosleep, as the Haply's I/O thread and the loop's own thread do) or spinning on the clock. What a
// tick costs once its caches have gone cold in a millisecond of sleep, apart from any device.
// spin_us: how long before each deadline the thread stops sleeping and spins on the clock (0: asleep until the
// deadline; 1000: spinning the whole period).
void ReportPaced(const char* name, int ticks, int spin_us) {
  Rig rig(kh::engine::MechanismKind::kFiveBar, kh::engine::Behaviour::kDynamic);
  for (int i = 0; i < 2000; ++i) rig.Tick();  // warm-up
  std::vector<double> wall(static_cast<std::size_t>(ticks));
  timespec next{};
  clock_gettime(CLOCK_MONOTONIC, &next);
  for (int i = 0; i < ticks; ++i) {
    next.tv_nsec += 1000000;
    if (next.tv_nsec >= 1000000000) {
      next.tv_nsec -= 1000000000;
      ++next.tv_sec;
    }
    if (spin_us > 0) {
      if (spin_us < 1000) {
        timespec early = next;
        early.tv_nsec -= spin_us * 1000L;
        if (early.tv_nsec < 0) {
          early.tv_nsec += 1000000000;
          --early.tv_sec;
        }
        while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &early, nullptr) != 0) {
        }
      }
      timespec now{};
      do {
        clock_gettime(CLOCK_MONOTONIC, &now);
      } while (now.tv_sec < next.tv_sec || (now.tv_sec == next.tv_sec && now.tv_nsec < next.tv_nsec));
    } else {
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, nullptr) != 0) {
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    rig.Tick();
    const auto t1 = std::chrono::steady_clock::now();
    wall[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::micro>(t1 - t0).count();
  }
  std::printf("%-28s wall ticks %7d  median %7.2f us  p99 %7.2f us  p99.9 %7.2f us  max %8.2f us\n", name, ticks,
              Percentile(wall, 0.5), Percentile(wall, 0.99), Percentile(wall, 0.999),
              *std::max_element(wall.begin(), wall.end()));
}

// Pins the calling thread to one CPU (threads it creates inherit it); false when the machine has no such CPU.
bool PinTo(int cpu) {
  if (cpu < 0) {
    cpu_set_t all;
    CPU_ZERO(&all);
    for (int c = 0; c < CPU_SETSIZE; ++c) CPU_SET(c, &all);
    return pthread_setaffinity_np(pthread_self(), sizeof all, &all) == 0;
  }
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(cpu, &one);
  return pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
}

// The Haply against the stand-in board, the hand walking a 6 mm square about the box's centre; the servo loop
// (five-bar, dynamic) ticks inside the device's I/O thread (LoopClock::kDeviceScheduler). pinned: the board's
// thread on CPU 0, the device's threads on CPU 1. A real board is hardware of its own; the stand-in is a thread
// of this process, and when the scheduler puts it on the I/O thread's CPU, the write that wakes it runs the
// board's work inside the write (see haptics_pty_cost_bench). Pinned, the exchange pays only for its own side.
enum class Pin { kNone, kApart, kTogether };
void ReportHaply(double seconds, Pin pin, double latency = 0.0) {
  if (pin != Pin::kNone && !PinTo(pin == Pin::kApart ? 0 : 1)) {
    std::printf("haply: cannot pin the board's thread\n");
    PinTo(-1);
    return;
  }
  kh::testing::FakeHaplyConfig bc;
  bc.latency = latency;  // answers this late at the host (USB), the board keeping up
  for (int i = 0; i <= 4 * static_cast<int>(seconds); ++i) {
    // 6 mm of the handle = 3 cm of the scene at the fitted scale 5: the scripted bench's square.
    const Eigen::Vector2d corners[4] = {{0.016, 0.087}, {0.022, 0.087}, {0.022, 0.093}, {0.016, 0.093}};
    bc.hand.push_back({0.25 * i, corners[i % 4]});
  }
  kh::testing::FakeHaplyBoard board(bc);
  if (!board.Start()) {
    std::printf("haply: the stand-in board did not start: %s\n", board.error().c_str());
    return;
  }
  if (pin != Pin::kNone && !PinTo(1)) {
    std::printf("haply: no CPU 1 to pin the device's threads to\n");
    PinTo(-1);
    return;
  }
  kh::haptics::HaplyParams hp;
  hp.port = board.port();
  hp.measure_cpu_time = true;
  hp.stall_timeout = 2.0;  // a machine shared with parallel builds starves threads beyond the default 0.2 s
  kh::haptics::HaplyDevice dev(hp);
  if (!dev.Open()) {
    std::printf("haply: %s\n", dev.message().c_str());
    return;
  }
  kh::haptics::MouseDevice mouse;
  kh::haptics::ServoLoopConfig c;
  c.sim.linkage = kinhaptics::mechanisms::DefaultLinkage(kh::engine::MechanismKind::kFiveBar);
  c.sim.behaviour = kh::engine::Behaviour::kDynamic;
  c.stylus_mapping = kh::haptics::FitStylusMapping({-0.1, 0.0}, {0.2, 0.3}, dev.info());
  c.start_device = kh::haptics::DeviceKind::kStylus;
  c.scheduler_stall_timeout = 2.0;
  kh::haptics::ServoLoop loop(c, kh::haptics::ServoDevices{&mouse, nullptr, &dev});
  loop.Start(kh::haptics::LoopClock::kDeviceScheduler);
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t good0 = dev.good_frames(), ticks0 = dev.frames();
  const auto end = t0 + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double good_rate = static_cast<double>(dev.good_frames() - good0) / took;
  const double tick_rate = static_cast<double>(dev.frames() - ticks0) / took;
  loop.Stop();
  const kh::haptics::Snapshot& s = loop.last();
  dev.Close();  // the histograms are read with the I/O thread stopped
  const auto line = [](const char* what, const kh::haptics::DurationHistogram& h) {
    std::printf("%-44s n %7llu  median %7.1f us  p99 %7.1f us  p99.9 %7.1f us  max %8.1f us\n", what,
                static_cast<unsigned long long>(h.count()), h.Percentile(0.5) * 1e6, h.Percentile(0.99) * 1e6,
                h.Percentile(0.999) * 1e6, h.max() * 1e6);
  };
  std::printf(
      "Haply (stand-in board on a pty, %.0f s, answers %.1f ms late, servo tick inside the I/O thread, %s, "
      "1 us bins):\n",
      seconds, latency * 1e3,
      pin == Pin::kApart      ? "board on CPU 0, device on CPU 1"
      : pin == Pin::kTogether ? "board and device on CPU 1"
                              : "threads where the scheduler puts them");
  std::printf("%-44s %.0f good frames/s of %.0f ticks/s\n", "fresh answers published", good_rate, tick_rate);
  // The target is absolute (1 kHz of fresh answers), so it is judged on good frames/s, not on the ticks that
  // ran; the load average says whether the figure was taken on a quiet machine.
  double load[1] = {-1.0};
  if (getloadavg(load, 1) != 1) load[0] = -1.0;
  const long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  if (latency > 0.0 && latency <= 1e-3) {
    std::printf("%-44s %s (%.0f good frames/s; load average %.1f on %ld CPUs%s)\n", "target >= 950 good frames/s",
                good_rate >= 950.0 ? "met" : "NOT met", good_rate, load[0], cpus,
                load[0] > 0.5 * static_cast<double>(cpus) ? ": a loaded machine, measure again quiet" : "");
  }
  line("exchange without the answer wait (tick incl.)", dev.exchange_compute());
  line("same, I/O thread CPU time (cpu)", dev.exchange_cpu());
  line("  of it: serial syscalls (kernel, pty)", dev.exchange_syscalls());
  line("  of it: the servo tick (frame hook)", dev.exchange_hook());
  line("  of it: the driver's own work", dev.exchange_own());
  line("wait for the board's answer (apart)", dev.answer_wait());
  line("listening for quiet after a bad exchange", dev.resync_wait());
  std::printf("%-44s ticks %llu  tick_time median %.1f us  p99.9 %.1f us  device %s  bad %llu  missed %llu\n",
              "servo loop", static_cast<unsigned long long>(s.stats.ticks), s.stats.tick_time.p50 * 1e6,
              s.stats.tick_time.p999 * 1e6, kh::haptics::ToString(s.device).data(),
              static_cast<unsigned long long>(dev.bad_frames()), static_cast<unsigned long long>(dev.missed_answers()));
  board.Stop();
}

void BM_TickFiveBarDynamicScripted(benchmark::State& state) {
  Rig rig(kh::engine::MechanismKind::kFiveBar, kh::engine::Behaviour::kDynamic);
  for (auto _ : state) rig.Tick();
}
BENCHMARK(BM_TickFiveBarDynamicScripted);

void BM_TickSerialKinematicScripted(benchmark::State& state) {
  Rig rig(kh::engine::MechanismKind::kSerial, kh::engine::Behaviour::kKinematic);
  for (auto _ : state) rig.Tick();
}
BENCHMARK(BM_TickSerialKinematicScripted);

void BM_TickFiveBarDynamicWithKinematicGhost(benchmark::State& state) {
  Rig rig(kh::engine::MechanismKind::kFiveBar, kh::engine::Behaviour::kDynamic, true);
  for (auto _ : state) rig.Tick();
}
BENCHMARK(BM_TickFiveBarDynamicWithKinematicGhost);

}  // namespace

// KINHAPTICS_BENCH_TICKS_ONLY=N: only N five-bar dynamic ticks after the warm-up, then exit; for counting the
// tick's instructions, which do not depend on the machine's load (valgrind --tool=callgrind
// --toggle-collect='*TicksOnly*'), before and after a change.
__attribute__((noinline)) void TicksOnly(Rig& rig, int n) {
  for (int i = 0; i < n; ++i) rig.Tick();
}

int main(int argc, char** argv) {
  if (const char* only = std::getenv("KINHAPTICS_BENCH_TICKS_ONLY")) {
    Rig rig(kh::engine::MechanismKind::kFiveBar, kh::engine::Behaviour::kDynamic);
    for (int i = 0; i < 2000; ++i) rig.Tick();  // warm-up, as Report's
    TicksOnly(rig, std::max(1, std::atoi(only)));
    return 0;
  }
  if (const char* only = std::getenv("KINHAPTICS_BENCH_HAPLY_ONLY")) {
    // Only the Haply's part: the exchange's own work, its syscalls and the answer wait, at 0, 1 and 6 ms of
    // USB latency.
    const double s = std::max(1.0, std::atof(only));
    ReportHaply(s, Pin::kNone, 0.0);
    ReportHaply(s, Pin::kApart, 0.0);
    ReportHaply(s, Pin::kNone, 0.001);
    ReportHaply(s, Pin::kNone, 0.006);
    PinTo(-1);
    return 0;
  }
  int ticks = 100000;
  if (argc > 1 && argv[1][0] != '-') {
    ticks = std::max(1000, std::atoi(argv[1]));
    for (int i = 1; i + 1 < argc; ++i) argv[i] = argv[i + 1];  // drop it, keep argv[0] for benchmark
    --argc;
  }
  std::printf("Per-tick durations of ServoLoop::Tick (wall: steady_clock; cpu: CLOCK_THREAD_CPUTIME_ID):\n");
  Report("fivebar dynamic scripted", kh::engine::MechanismKind::kFiveBar, kh::engine::Behaviour::kDynamic, ticks);
  Report("fivebar kinematic scripted", kh::engine::MechanismKind::kFiveBar, kh::engine::Behaviour::kKinematic, ticks);
  Report("serial dynamic scripted", kh::engine::MechanismKind::kSerial, kh::engine::Behaviour::kDynamic, ticks);
  Report("serial kinematic scripted", kh::engine::MechanismKind::kSerial, kh::engine::Behaviour::kKinematic, ticks);
  Report("fivebar dyn + kin ghost", kh::engine::MechanismKind::kFiveBar, kh::engine::Behaviour::kDynamic, ticks, true);
  Report("fivebar kin + dyn ghost", kh::engine::MechanismKind::kFiveBar, kh::engine::Behaviour::kKinematic, ticks,
         true);
  Report("serial dyn + kin ghost", kh::engine::MechanismKind::kSerial, kh::engine::Behaviour::kDynamic, ticks, true);
  Report("serial kin + dyn ghost", kh::engine::MechanismKind::kSerial, kh::engine::Behaviour::kKinematic, ticks, true);
  std::printf("The five-bar dynamic tick at 1 kHz (one per ms, absolute deadlines):\n");
  ReportPaced("fivebar dyn, asleep between", std::min(ticks, 10000), 0);
  ReportPaced("fivebar dyn, spin last 50 us", std::min(ticks, 10000), 50);
  ReportPaced("fivebar dyn, spin last 200 us", std::min(ticks, 10000), 200);
  ReportPaced("fivebar dyn, spinning between", std::min(ticks, 10000), 1000);
  const char* haply_s = std::getenv("KINHAPTICS_BENCH_HAPLY_SECONDS");
  const double haply_seconds = haply_s != nullptr ? std::max(1.0, std::atof(haply_s)) : 10.0;
  ReportHaply(haply_seconds, Pin::kNone);
  ReportHaply(haply_seconds, Pin::kApart);
  ReportHaply(haply_seconds, Pin::kTogether);
  PinTo(-1);
  ReportHaply(haply_seconds, Pin::kNone, 0.001);
  ReportHaply(haply_seconds, Pin::kNone, 0.006);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
