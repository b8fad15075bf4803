#pragma once
/// The workspace map's per-cell buffers: CellVector<T>, a std::vector whose allocator asks the kernel for a
/// buffer of 1 MiB or more in 2 MiB pages; CellBuffer<T>, the same storage left uninitialized.
///
/// Why: a fresh 1024 x 1024 five-bar map writes about 85 MB of new memory. On a virtual machine the first
/// touch of every 4 KiB page is a fault that the host must back (about 3 ms per MB on this project's VM,
/// against about 0.2 ms per MB in 2 MiB pages), and those faults, not the sampling, were most of a one-shot
/// map's time. A large buffer is therefore mapped 2 MiB-aligned and advised as huge pages
/// (madvise(MADV_HUGEPAGE), which the kernel's default transparent-huge-page mode "madvise" honours) before
/// anything touches it, and starts a different number of cache lines into that mapping, so that cell k of the
/// map's twenty-odd fields does not fall into one cache set. Where the kernel offers no huge pages the buffer is simply
/// in 4 KiB pages; the values are the same either way. Smaller buffers (the GUI's maps of up to 192 x 192 cells) come
/// from operator new. A buffer of 1 to 2 MiB takes a whole 2 MiB page once touched: at most 1 MiB more per buffer, for
/// a tenth of the faults.
#include <cstddef>
#include <type_traits>
#include <utility>
#include <vector>

namespace kinhaptics::mechanisms {

/// Raw storage for CellAllocator: `bytes` bytes aligned for any cell type; throws std::bad_alloc.
void* AllocateCells(std::size_t bytes);
/// Returns storage from AllocateCells(bytes) (the same `bytes`).
void FreeCells(void* p, std::size_t bytes) noexcept;

template <class T>
struct CellAllocator {
  using value_type = T;
  CellAllocator() noexcept = default;
  template <class U>
  CellAllocator(const CellAllocator<U>&) noexcept {}  // NOLINT: rebinding, as std::allocator
  T* allocate(std::size_t n) { return static_cast<T*>(AllocateCells(n * sizeof(T))); }
  void deallocate(T* p, std::size_t n) noexcept { FreeCells(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const CellAllocator<U>&) const noexcept {
    return true;
  }
};

/// One value per cell of a map (nx * ny, row-major from the box's lower left).
template <class T>
using CellVector = std::vector<T, CellAllocator<T>>;

/// n cells from AllocateCells that are written before they are read: not initialized (T trivial), for
/// buffers such as a figure's pixels or a PNG's scanlines. Owns them; moves, does not copy.
template <class T>
class CellBuffer {
  static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>);

 public:
  CellBuffer() = default;
  explicit CellBuffer(std::size_t n) : p_(static_cast<T*>(AllocateCells(n * sizeof(T)))), n_(n) {}
  CellBuffer(CellBuffer&& o) noexcept : p_(std::exchange(o.p_, nullptr)), n_(std::exchange(o.n_, 0)) {}
  CellBuffer& operator=(CellBuffer&& o) noexcept {
    if (this != &o) {
      Release();
      p_ = std::exchange(o.p_, nullptr);
      n_ = std::exchange(o.n_, 0);
    }
    return *this;
  }
  ~CellBuffer() { Release(); }

  T* data() const { return p_; }
  std::size_t size() const { return n_; }

 private:
  void Release() noexcept {
    if (p_ != nullptr) FreeCells(p_, n_ * sizeof(T));
  }
  T* p_ = nullptr;
  std::size_t n_ = 0;
};

}  // namespace kinhaptics::mechanisms
