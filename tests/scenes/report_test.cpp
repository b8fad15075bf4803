// Tests scenes/src/report.cpp: the per-case tables, the medians' ratio and the rank tests on known numbers.
#include "kinhaptics/scenes/report.h"

#include <gtest/gtest.h>

namespace kinhaptics::scenes {
namespace {

// Hand-computed values are printed to 6+ digits; this covers their rounding.
constexpr double kTol = 1e-6;

TrialResult Trial(const std::string& mech, const std::string& name, const std::string& device, bool ff, double t,
                  bool reached = true, const std::string& who = "") {
  TrialResult r;
  r.scene = "s.toml";
  r.mechanism = mech;
  r.case_name = name;
  r.device = device;
  r.force_feedback = ff;
  r.behaviour = "kinematic";
  r.reached = reached;
  r.time_s = t;
  r.index_min = 0.2 + t / 100;
  r.index_max = 0.9 - t / 100;
  r.participant = who;
  return r;
}

std::vector<TrialResult> SmallLog() {
  std::vector<TrialResult> v;
  for (double t : {4.0, 5.0, 6.0, 9.0}) v.push_back(Trial("serial", "smooth", "mouse", true, t));
  v.push_back(Trial("serial", "smooth", "mouse", true, 20.0, false));  // not reached: not in the times
  for (double t : {3.0, 3.5, 4.0}) v.push_back(Trial("serial", "smooth", "stylus", true, t));
  v.push_back(Trial("serial", "smooth", "stylus", false, 7.0));
  for (double t : {10.0, 11.0, 12.0, 13.0, 14.0}) v.push_back(Trial("fivebar", "close", "mouse", true, t));
  for (double t : {5.0, 6.0, 7.0, 8.0, 9.0}) v.push_back(Trial("fivebar", "close", "stylus", true, t));
  return v;
}

const ReportGroup* Find(const Report& r, const std::string& mech, const std::string& device, bool ff) {
  for (const auto& g : r.groups) {
    if (g.mechanism == mech && g.device == device && g.force_feedback == ff) return &g;
  }
  return nullptr;
}

TEST(ReportTest, GroupsGiveTheExpectedNumbers) {
  const Report r = ComputeReport(SmallLog());
  ASSERT_EQ(r.groups.size(), 5u);
  const ReportGroup* m = Find(r, "serial", "mouse", true);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->trials, 5);
  EXPECT_EQ(m->n, 4);
  EXPECT_NEAR(m->mean, 6.0, kTol);
  EXPECT_NEAR(m->median, 5.5, kTol);
  EXPECT_NEAR(m->stddev, 2.160247, kTol);  // sqrt(14 / 3)
  EXPECT_EQ(m->min, 4.0);
  EXPECT_EQ(m->max, 9.0);
  EXPECT_NEAR(m->index_min, 0.24, kTol);  // from the 4 s trial
  EXPECT_NEAR(m->index_max, 0.86, kTol);
  const ReportGroup* off = Find(r, "serial", "stylus", false);
  ASSERT_NE(off, nullptr);
  EXPECT_EQ(off->n, 1);
  EXPECT_EQ(off->stddev, 0.0);
}

TEST(ReportTest, MouseAgainstStylusRatioAndTest) {
  const Report r = ComputeReport(SmallLog());
  ASSERT_EQ(r.comparisons.size(), 2u);
  const DeviceComparison* serial = nullptr;
  const DeviceComparison* fivebar = nullptr;
  for (const auto& c : r.comparisons) (c.mechanism == "serial" ? serial : fivebar) = &c;
  ASSERT_TRUE(serial && fivebar);
  // Serial: mouse 4, 5, 6, 9 against stylus 3, 3.5, 4, 7: medians 5.5 and 3.75; too few for a test.
  EXPECT_NEAR(serial->median_mouse, 5.5, kTol);
  EXPECT_NEAR(serial->median_stylus, 3.75, kTol);
  EXPECT_NEAR(serial->ratio, 5.5 / 3.75, kTol);
  EXPECT_FALSE(serial->test.has_value());
  EXPECT_FALSE(serial->note.empty());
  // Five-bar: every mouse time above every stylus time: U = 25, z = 2.506718, p = 0.012186.
  ASSERT_TRUE(fivebar->test.has_value());
  EXPECT_EQ(fivebar->test->name, "mann-whitney");
  EXPECT_NEAR(fivebar->test->statistic, 25.0, kTol);
  EXPECT_NEAR(fivebar->test->z, 2.5067182, kTol);
  EXPECT_NEAR(fivebar->test->p, 0.0121858, kTol);
  EXPECT_NEAR(fivebar->ratio, 12.0 / 7.0, kTol);
}

TEST(ReportTest, PairedParticipantsUseWilcoxon) {
  std::vector<TrialResult> v;
  for (int i = 1; i <= 6; ++i) {
    const std::string who = "p" + std::to_string(i);
    v.push_back(Trial("serial", "smooth", "mouse", true, 10.0 + i, true, who));
    v.push_back(Trial("serial", "smooth", "stylus", true, 10.0, true, who));
  }
  const Report r = ComputeReport(v);
  ASSERT_EQ(r.comparisons.size(), 1u);
  ASSERT_TRUE(r.comparisons[0].test.has_value());
  EXPECT_EQ(r.comparisons[0].test->name, "wilcoxon");
  // Differences 1..6, all positive: W+ = 21, z = 2.096570, p = 0.036032.
  EXPECT_NEAR(r.comparisons[0].test->statistic, 21.0, kTol);
  EXPECT_NEAR(r.comparisons[0].test->z, 2.0965697, kTol);
  EXPECT_NEAR(r.comparisons[0].test->p, 0.0360317, kTol);
}

TEST(ReportTest, MannWhitneyCorrectsForTies) {
  // a = 1, 2, 2, 3 and b = 2, 3, 4, 5: U = 2.5, ties term 30, z = -1.488351, p = 0.136658.
  const auto t = MannWhitney({1, 2, 2, 3}, {2, 3, 4, 5});
  ASSERT_TRUE(t.has_value());
  EXPECT_NEAR(t->statistic, 2.5, kTol);
  EXPECT_NEAR(t->z, -1.4883514, kTol);
  EXPECT_NEAR(t->p, 0.1366582, kTol);
  EXPECT_FALSE(MannWhitney({}, {1.0}).has_value());
  EXPECT_FALSE(WilcoxonSignedRank({0.0, 0.0}).has_value());
}

TEST(ReportTest, ScenesAreGroupedByFileName) {
  TrialResult a = Trial("serial", "smooth", "mouse", true, 4.0), b = a;
  a.scene = "scenes/default.toml";
  b.scene = "/work/kinhaptics/scenes/default.toml";
  const Report r = ComputeReport({a, b});
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].scene, "default.toml");
  EXPECT_EQ(r.groups[0].n, 2);
}

TEST(ReportTest, MedianOfEvenAndOddCounts) {
  EXPECT_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(Median({}), 0.0);
}

TEST(ReportTest, FormatShowsEveryGroupAndTheComparison) {
  const std::string text = FormatReport(ComputeReport(SmallLog()));
  EXPECT_NE(text.find("case s.toml  serial / smooth"), std::string::npos) << text;
  EXPECT_NE(text.find("case s.toml  fivebar / close"), std::string::npos) << text;
  EXPECT_NE(text.find("5.500"), std::string::npos) << text;  // the mouse median
  EXPECT_NE(text.find("ratio mouse/stylus 1.467"), std::string::npos) << text;
  EXPECT_NE(text.find("mann-whitney U 25.0, z 2.507, p 0.0122"), std::string::npos) << text;
  EXPECT_EQ(FormatReport(ComputeReport({})), "no trials\n");
}

}  // namespace
}  // namespace kinhaptics::scenes
