#pragma once
/// Lock-free single-producer single-consumer primitives for the servo loop: no allocation after
/// construction, no locks, no plain variables shared between threads.
///   TripleBuffer<T>: the writer publishes whole values, the reader takes the newest (never blocks, never
///                    tears: three slots and an atomic index exchange).
///   SpscQueue<T, N>: bounded FIFO of N - 1 elements (ring buffer with acquire/release indices).

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace kinhaptics::haptics {

template <typename T>
class TripleBuffer {
  // Slots are assigned on the servo thread: T's copy must not allocate or throw. Fixed-size Eigen types
  // and plain data qualify, though Eigen does not declare its assignment noexcept.
  static_assert(std::is_copy_assignable_v<T>);

 public:
  TripleBuffer() = default;
  explicit TripleBuffer(const T& initial) { slots_.fill(initial); }

  /// Writer thread: publishes v (copies it into the back slot, then swaps it in).
  void Write(const T& v) noexcept {
    slots_[back_] = v;
    const std::uint8_t prev = middle_.exchange(static_cast<std::uint8_t>(back_ | kFresh), std::memory_order_acq_rel);
    back_ = prev & kIndexMask;
  }
  /// Reader thread: copies the newest published value into *out; false when nothing new since the last Read
  /// (*out then holds the same value as before: the reader's own slot is copied again).
  bool Read(T* out) noexcept {
    bool fresh = false;
    if (middle_.load(std::memory_order_relaxed) & kFresh) {
      const std::uint8_t prev = middle_.exchange(front_, std::memory_order_acq_rel);
      front_ = prev & kIndexMask;
      fresh = true;
    }
    *out = slots_[front_];
    return fresh;
  }

 private:
  static constexpr std::uint8_t kFresh = 0x4;
  static constexpr std::uint8_t kIndexMask = 0x3;
  std::array<T, 3> slots_{};
  std::atomic<std::uint8_t> middle_{1};
  std::uint8_t back_ = 0;   // writer-owned
  std::uint8_t front_ = 2;  // reader-owned
};

template <typename T, std::size_t N>
class SpscQueue {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "N must be a power of two");
  static_assert(std::is_copy_assignable_v<T>);  // as for TripleBuffer: copies never allocate or throw

 public:
  /// Producer thread: false (nothing queued) when full.
  bool Push(const T& v) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = (head + 1) & (N - 1);
    if (next == tail_.load(std::memory_order_acquire)) return false;
    slots_[head] = v;
    head_.store(next, std::memory_order_release);
    return true;
  }
  /// Consumer thread: false when empty.
  bool Pop(T* out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *out = slots_[tail];
    tail_.store((tail + 1) & (N - 1), std::memory_order_release);
    return true;
  }
  static constexpr std::size_t capacity() { return N - 1; }

 private:
  std::array<T, N> slots_{};
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
};

}  // namespace kinhaptics::haptics
