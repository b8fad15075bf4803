#pragma once
/// A preallocated histogram of durations (1 us bins up to 10 ms, one overflow bin) with percentiles:
/// the servo loop's period, jitter and tick-time statistics. Add() never allocates.

#include <array>
#include <cstdint>

namespace kinhaptics::haptics {

class DurationHistogram {
 public:
  static constexpr int kBins = 10000;        ///< 1 us bins covering [0, 10 ms)
  static constexpr double kBinWidth = 1e-6;  ///< [s]

  void Clear();
  /// Records a duration [s] (negative counts as 0, beyond 10 ms goes to the overflow bin).
  void Add(double seconds);
  std::uint64_t count() const { return count_; }
  double max() const { return max_; }                                                ///< [s]
  double mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }  ///< [s]
  /// The q-quantile (q in [0, 1]) [s], bin-centred (resolution 1 us); 0 when empty; the overflow bin
  /// reports max().
  double Percentile(double q) const;
  /// Count in bin i (0 .. kBins; kBins is the overflow bin).
  std::uint32_t bin(int i) const { return bins_[i]; }

 private:
  std::array<std::uint32_t, kBins + 1> bins_{};
  std::uint64_t count_ = 0;
  double sum_ = 0;
  double max_ = 0;
};

/// Percentile summary of one histogram [s].
struct DurationSummary {
  double p50 = 0, p99 = 0, p999 = 0, max = 0, mean = 0;
  std::uint64_t count = 0;
};
DurationSummary Summarize(const DurationHistogram& h);

}  // namespace kinhaptics::haptics
