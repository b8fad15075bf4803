// Tests timing_stats.cpp: histogram percentiles at 1 us resolution, the overflow bin, and Summarize.
#include "kinhaptics/haptics/timing_stats.h"

#include <gtest/gtest.h>

#include <memory>

namespace kinhaptics::haptics {
namespace {

constexpr double kBinTol = 1e-6;  // one histogram bin

TEST(TimingStatsTest, PercentilesOfAUniformSpread) {
  auto h = std::make_unique<DurationHistogram>();
  for (int us = 1; us <= 1000; ++us) h->Add(us * 1e-6);
  EXPECT_EQ(h->count(), 1000u);
  EXPECT_NEAR(h->Percentile(0.5), 500e-6, kBinTol);
  EXPECT_NEAR(h->Percentile(0.99), 990e-6, kBinTol);
  EXPECT_NEAR(h->max(), 1000e-6, 1e-15);
  EXPECT_NEAR(h->mean(), 500.5e-6, 1e-12);
  const DurationSummary s = Summarize(*h);
  EXPECT_NEAR(s.p50, h->Percentile(0.5), 1e-15);
  EXPECT_NEAR(s.p99, h->Percentile(0.99), 1e-15);
  EXPECT_NEAR(s.p999, h->Percentile(0.999), 1e-15);
}

TEST(TimingStatsTest, OverflowReportsTheMaximum) {
  auto h = std::make_unique<DurationHistogram>();
  for (int i = 0; i < 998; ++i) h->Add(1e-3);
  h->Add(0.05);
  h->Add(0.07);
  EXPECT_NEAR(h->Percentile(0.999), 0.07, 1e-12);
  EXPECT_NEAR(h->Percentile(0.5), 1e-3, kBinTol);
}

TEST(TimingStatsTest, ClearAndEmpty) {
  auto h = std::make_unique<DurationHistogram>();
  EXPECT_EQ(h->Percentile(0.5), 0.0);
  h->Add(-1.0);  // counted as 0
  EXPECT_EQ(h->count(), 1u);
  h->Clear();
  EXPECT_EQ(h->count(), 0u);
  EXPECT_EQ(Summarize(*h).p99, 0.0);
}

}  // namespace
}  // namespace kinhaptics::haptics
