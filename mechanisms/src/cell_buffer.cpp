// CellAllocator's storage (cell_buffer.h): buffers of 1 MiB or more mapped 2 MiB-aligned and advised as huge
// pages, smaller ones from operator new.
#include "kinhaptics/mechanisms/cell_buffer.h"

#include <atomic>
#include <cstdint>
#include <new>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace kinhaptics::mechanisms {

#if defined(__linux__) && defined(MADV_HUGEPAGE)

namespace {

constexpr std::size_t kHuge = std::size_t{2} << 20;
constexpr std::size_t kLarge = std::size_t{1} << 20;  // from here on in huge pages

// Each large buffer starts a different number of cache lines into its first huge page. Buffers that all
// started on a 2 MiB boundary would put cell k of every field in the same cache set, and the map's inner
// loop, which writes cell k of some twenty fields at once, would evict its own lines (measured: the warm
// five-bar 1024 x 1024 map 57 ms against 37 ms). 17 lines apart, 32 starts, reach every set of a 4 KiB way.
constexpr std::size_t kColourStep = 17 * 64;
constexpr std::size_t kColours = 32;
constexpr std::size_t kMaxOffset = (kColours - 1) * kColourStep;
std::atomic<std::size_t> g_next_colour{0};

std::size_t RoundUp(std::size_t bytes) { return (bytes + kMaxOffset + kHuge - 1) & ~(kHuge - 1); }

}  // namespace

void* AllocateCells(std::size_t bytes) {
  if (bytes < kLarge) return ::operator new(bytes);
  const std::size_t len = RoundUp(bytes);
  // One huge page more than needed, then the unaligned head and the tail given back.
  void* raw = mmap(nullptr, len + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) throw std::bad_alloc();
  const std::uintptr_t at = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t begin = (at + kHuge - 1) & ~(kHuge - 1);
  if (begin > at) munmap(raw, begin - at);
  if (const std::size_t tail = at + len + kHuge - (begin + len); tail > 0) {
    munmap(reinterpret_cast<void*>(begin + len), tail);
  }
  static_cast<void>(madvise(reinterpret_cast<void*>(begin), len, MADV_HUGEPAGE));  // refused: 4 KiB pages
  const std::size_t colour = g_next_colour.fetch_add(1, std::memory_order_relaxed) % kColours;
  return reinterpret_cast<void*>(begin + colour * kColourStep);
}

void FreeCells(void* p, std::size_t bytes) noexcept {
  if (bytes < kLarge) {
    ::operator delete(p);
    return;
  }
  // The mapping starts at the huge page that holds p (its offset is below one huge page).
  munmap(reinterpret_cast<void*>(reinterpret_cast<std::uintptr_t>(p) & ~(kHuge - 1)), RoundUp(bytes));
}

#else

void* AllocateCells(std::size_t bytes) { return ::operator new(bytes); }
void FreeCells(void* p, std::size_t) noexcept { ::operator delete(p); }

#endif

}  // namespace kinhaptics::mechanisms
