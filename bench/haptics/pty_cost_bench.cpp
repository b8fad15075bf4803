// Benchmark: what the Haply exchange's syscalls cost on a pseudo-terminal by themselves, with a minimal board on
// the other side (it answers each packet with 9 bytes after WORK_NS of work, default 0): read() with nothing
// there (EAGAIN), ioctl(TIOCOUTQ), write() of a 10-byte packet (which wakes the board), poll + read of the answer;
// each exchange after a 0.9 ms sleep, as the I/O thread's. Run it under `taskset -c 0` with WORK_NS = 20000 to
// see the board's work land inside the write when both threads share a core (wake-up preemption).
// First, the price of any syscall on this machine (getppid, which does nothing): a virtual machine that traps
// syscalls (this project's test VM: about 1.5 us, against 0.05 to 0.2 us on bare metal) pays it on each of the
// exchange's four.
// Usage: haptics_pty_cost_bench [WORK_NS]
#include <fcntl.h>
#include <poll.h>
#include <pty.h>
#include <sys/ioctl.h>
#include <sys/syscall.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <thread>
#include <vector>
static long long ns() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1000000000LL + t.tv_nsec;
}
static void pr(const char* w, std::vector<double> v) {
  std::sort(v.begin(), v.end());
  auto q = [&](double p) { return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))]; };
  std::printf("%-34s median %6.1f us  p99 %6.1f us  p99.9 %6.1f us\n", w, q(0.5), q(0.99), q(0.999));
}
long long work_ns = 0;
int main(int argc, char** argv) {
  if (argc > 1) work_ns = std::atoll(argv[1]);
  {
    const int k = 200000;
    const long long a = ns();
    for (int i = 0; i < k; ++i) syscall(SYS_getppid);
    std::printf("%-34s mean   %6.2f us\n", "a syscall that does nothing", static_cast<double>(ns() - a) * 1e-3 / k);
  }
  int m, s;
  if (openpty(&m, &s, nullptr, nullptr, nullptr) != 0) return 1;
  termios t;
  tcgetattr(s, &t);
  cfmakeraw(&t);
  tcsetattr(s, TCSANOW, &t);
  fcntl(s, F_SETFL, O_NONBLOCK);
  std::atomic<bool> stop{false};
  std::thread board([&] {  // reads packets, answers 9 bytes
    unsigned char b[64];
    while (!stop) {
      pollfd p{m, POLLIN, 0};
      if (poll(&p, 1, 50) <= 0) continue;
      if (read(m, b, sizeof b) > 0) {
        long long e = ns() + work_ns;
        while (ns() < e) {
        }
        unsigned char a[9] = {5};
        if (write(m, a, 9) != 9) break;
      }
    }
  });
  const int n = 5000;
  std::vector<double> r_eagain, w, ioc, wait;
  unsigned char rx[64], pkt[10] = {2, 5};
  for (int i = 0; i < n; ++i) {
    timespec d{0, 900000};
    nanosleep(&d, nullptr);
    long long t0 = ns();
    const ssize_t stale = read(s, rx, sizeof rx);
    long long t1 = ns();
    (void)stale;
    int q;
    ioctl(s, TIOCOUTQ, &q);
    long long t2 = ns();
    if (write(s, pkt, sizeof pkt) != sizeof pkt) return 1;
    long long t3 = ns();
    pollfd p{s, POLLIN, 0};
    poll(&p, 1, 10);
    const ssize_t got = read(s, rx, sizeof rx);
    long long t4 = ns();
    (void)got;
    r_eagain.push_back(static_cast<double>(t1 - t0) * 1e-3);
    ioc.push_back(static_cast<double>(t2 - t1) * 1e-3);
    w.push_back(static_cast<double>(t3 - t2) * 1e-3);
    wait.push_back(static_cast<double>(t4 - t3) * 1e-3);
  }
  stop = true;
  board.join();
  pr("read, nothing there (EAGAIN)", r_eagain);
  pr("ioctl TIOCOUTQ", ioc);
  pr("write 10 bytes (wakes the board)", w);
  pr("poll + read of the answer (wait)", wait);
}
