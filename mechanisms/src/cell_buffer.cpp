// CellAllocator's storage (cell_buffer.h): buffers of 1 MiB or more mapped 2 MiB-aligned and advised as huge
// pages, smaller ones from operator new.
#include "kinhaptics/mechanisms/cell_buffer.h"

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

std::size_t RoundUp(std::size_t bytes) { return (bytes + kHuge - 1) & ~(kHuge - 1); }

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
  void* p = reinterpret_cast<void*>(begin);
  static_cast<void>(madvise(p, len, MADV_HUGEPAGE));  // advice: refused, the buffer stays in 4 KiB pages
  return p;
}

void FreeCells(void* p, std::size_t bytes) noexcept {
  if (bytes < kLarge) {
    ::operator delete(p);
    return;
  }
  munmap(p, RoundUp(bytes));
}

#else

void* AllocateCells(std::size_t bytes) { return ::operator new(bytes); }
void FreeCells(void* p, std::size_t) noexcept { ::operator delete(p); }

#endif

}  // namespace kinhaptics::mechanisms
