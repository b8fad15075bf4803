#include "kinhaptics/haptics/timing_stats.h"

#include <algorithm>
#include <cmath>

namespace kinhaptics::haptics {

void DurationHistogram::Clear() {
  bins_.fill(0);
  count_ = 0;
  sum_ = 0;
  max_ = 0;
}

void DurationHistogram::Add(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0) seconds = 0.0;
  const double b = seconds / kBinWidth;
  const int bin = b >= kBins ? kBins : static_cast<int>(b);
  ++bins_[bin];
  ++count_;
  sum_ += seconds;
  max_ = std::max(max_, seconds);
}

double DurationHistogram::Percentile(double q) const {
  if (count_ == 0) return 0.0;
  q = std::clamp(q, 0.0, 1.0);
  // The smallest bin whose cumulative count reaches ceil(q * count) (at least 1).
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  std::uint64_t cumulative = 0;
  for (int i = 0; i <= kBins; ++i) {
    cumulative += bins_[i];
    if (cumulative >= rank) {
      if (i == kBins) return max_;
      return std::min((i + 0.5) * kBinWidth, max_);
    }
  }
  return max_;
}

DurationSummary Summarize(const DurationHistogram& h) {
  DurationSummary s;
  s.count = h.count();
  s.max = h.max();
  s.mean = h.mean();
  if (s.count == 0) return s;
  // One pass over the bins for the three quantiles (the servo loop calls this every few hundred ticks).
  const double qs[3] = {0.5, 0.99, 0.999};
  double* outs[3] = {&s.p50, &s.p99, &s.p999};
  std::uint64_t ranks[3];
  for (int k = 0; k < 3; ++k) {
    ranks[k] = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(qs[k] * static_cast<double>(s.count))));
  }
  int k = 0;
  std::uint64_t cumulative = 0;
  for (int i = 0; i <= DurationHistogram::kBins && k < 3; ++i) {
    cumulative += h.bin(i);
    while (k < 3 && cumulative >= ranks[k]) {
      *outs[k] = i == DurationHistogram::kBins ? s.max : std::min((i + 0.5) * DurationHistogram::kBinWidth, s.max);
      ++k;
    }
  }
  return s;
}

}  // namespace kinhaptics::haptics
