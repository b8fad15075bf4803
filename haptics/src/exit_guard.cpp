#include "kinhaptics/haptics/exit_guard.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <mutex>
#include <thread>

namespace kinhaptics::haptics {
namespace {

constexpr int kSlots = 8;
struct Slot {
  ForceStopFn fn = nullptr;
  void* ctx = nullptr;
};

std::mutex& StopsMutex() {
  static std::mutex m;
  return m;
}
Slot g_slots[kSlots];  // guarded by StopsMutex()
std::atomic<int> g_signal{0};
std::atomic<double> g_grace{0.0};
int g_pipe[2] = {-1, -1};

void OnSignal(int sig) {
  // Async-signal-safe only: the number goes down the pipe; the guard's thread does the rest.
  const int saved = errno;
  const unsigned char b = static_cast<unsigned char>(sig);
  [[maybe_unused]] const ssize_t w = ::write(g_pipe[1], &b, 1);
  errno = saved;
}

void GuardMain() {
  for (;;) {
    unsigned char b = 0;
    const ssize_t r = ::read(g_pipe[0], &b, 1);
    if (r < 0 && errno == EINTR) continue;
    if (r != 1) return;
    const int sig = b;
    const bool first = g_signal.load(std::memory_order_acquire) == 0;
    if (first) g_signal.store(sig, std::memory_order_release);
    RunForceStops();
    if (first) {
      // A grace time: the program ends itself (and closes its devices); else, or when it does not in time,
      // the signal's own action ends it. A second signal cuts the grace short.
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(g_grace.load());
      while (std::chrono::steady_clock::now() < until) {
        pollfd p{g_pipe[0], POLLIN, 0};
        if (poll(&p, 1, 5) > 0) {
          unsigned char again = 0;
          if (::read(g_pipe[0], &again, 1) == 1) {
            RunForceStops();
            break;
          }
        }
      }
    }
    struct sigaction sa {};
    sa.sa_handler = SIG_DFL;
    sigemptyset(&sa.sa_mask);
    sigaction(sig, &sa, nullptr);
    ::kill(::getpid(), sig);
    return;
  }
}

}  // namespace

void InstallStopSignals(double grace_s) {
  g_grace.store(grace_s > 0.0 ? grace_s : 0.0);
  static std::once_flag once;
  std::call_once(once, [] {
    if (::pipe2(g_pipe, O_CLOEXEC) != 0) return;
    std::thread(GuardMain).detach();
    struct sigaction sa {};
    sa.sa_handler = OnSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
  });
}

int StopSignal() { return g_signal.load(std::memory_order_acquire); }

int RegisterForceStop(ForceStopFn fn, void* ctx) {
  std::lock_guard<std::mutex> lock(StopsMutex());
  for (int i = 0; i < kSlots; ++i) {
    if (g_slots[i].fn == nullptr) {
      g_slots[i] = {fn, ctx};
      return i;
    }
  }
  return -1;
}

void UnregisterForceStop(int slot) {
  if (slot < 0 || slot >= kSlots) return;
  std::lock_guard<std::mutex> lock(StopsMutex());
  g_slots[slot] = {};
}

void RunForceStops() {
  std::lock_guard<std::mutex> lock(StopsMutex());
  for (const Slot& s : g_slots) {
    if (s.fn != nullptr) s.fn(s.ctx);
  }
}

}  // namespace kinhaptics::haptics
