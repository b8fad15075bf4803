// Tests evaluation/src/report.cpp and report_stats.cpp: the groups' numbers (median, quartiles, ...), the
// comparisons and the rank tests, exact and approximate, against values worked out by hand; the text, CSV and
// JSON forms.
#include "kinhaptics/evaluation/report.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

namespace kinhaptics::evaluation {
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
  // The mouse with feedback off: the paper's mouse (colour and cursor size only).
  for (double t : {4.0, 5.0, 6.0, 9.0}) v.push_back(Trial("serial", "smooth", "mouse", false, t));
  v.push_back(Trial("serial", "smooth", "mouse", false, 20.0, false));  // not reached: not in the times
  for (double t : {3.0, 3.5, 4.0}) v.push_back(Trial("serial", "smooth", "stylus", true, t));
  v.push_back(Trial("serial", "smooth", "stylus", false, 7.0));
  for (double t : {10.0, 11.0, 12.0, 13.0, 14.0}) v.push_back(Trial("fivebar", "close", "mouse", false, t));
  for (double t : {5.0, 6.0, 7.0, 8.0, 9.0}) v.push_back(Trial("fivebar", "close", "stylus", true, t));
  return v;
}

const ReportGroup* Find(const Report& r, const std::string& mech, const std::string& device, bool ff) {
  for (const auto& g : r.groups) {
    if (g.mechanism == mech && g.device == device && g.force_feedback == ff) return &g;
  }
  return nullptr;
}

// Trials of one case that felt different friction laws (one scene's c fitted into a Touch, the other as set)
// are two groups, the fitted one named by its law in the text and the JSON; the same law is one group.
TEST(ReportTest, TrialsThatFeltDifferentLawsAreGroupedApart) {
  std::vector<TrialResult> rows;
  for (int i = 0; i < 3; ++i) rows.push_back(Trial("serial", "close", "mouse", true, 10 + i));
  for (int i = 0; i < 2; ++i) {
    TrialResult r = Trial("serial", "close", "mouse", true, 20 + i);
    r.felt_c_n = 0.66;
    r.felt_scale = 0.44;
    rows.push_back(r);
  }
  const Report rep = ComputeReport(rows);
  ASSERT_EQ(rep.groups.size(), 2u);
  EXPECT_EQ(rep.groups[0].law, "");
  EXPECT_EQ(rep.groups[0].trials, 3);
  EXPECT_EQ(rep.groups[1].law, "felt c = 0.66 N (fitted x0.44)");
  EXPECT_EQ(rep.groups[1].trials, 2);
  const std::string text = FormatReport(rep);
  EXPECT_NE(text.find("(kinematic, felt c = 0.66 N (fitted x0.44))"), std::string::npos) << text;
  const std::string json = FormatReportJson(rep);
  EXPECT_NE(json.find("\"felt_law\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"felt c = 0.66 N (fitted x0.44)\""), std::string::npos) << json;
  rows.resize(3);
  EXPECT_EQ(ComputeReport(rows).groups.size(), 1u);
}

TEST(ReportTest, GroupsGiveTheExpectedNumbers) {
  const Report r = ComputeReport(SmallLog());
  ASSERT_EQ(r.groups.size(), 5u);
  const ReportGroup* m = Find(r, "serial", "mouse", false);
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->condition, "mouse");
  EXPECT_EQ(Find(r, "serial", "stylus", false)->condition, "stylus without force");
  EXPECT_EQ(m->trials, 5);
  EXPECT_EQ(m->n, 4);
  EXPECT_NEAR(m->mean, 6.0, kTol);
  EXPECT_NEAR(m->median, 5.5, kTol);
  // Quartiles of 4, 5, 6, 9 at positions 3 q: q1 = 4 + 0.75 (5 - 4), q3 = 6 + 0.25 (9 - 6).
  EXPECT_NEAR(m->q1, 4.75, kTol);
  EXPECT_NEAR(m->q3, 6.75, kTol);
  EXPECT_NEAR(m->iqr(), 2.0, kTol);
  EXPECT_EQ(m->behaviour, "kinematic");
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

const Comparison* FindComparison(const Report& r, const std::string& mech, const std::string& a) {
  for (const auto& c : r.comparisons) {
    if (c.mechanism == mech && c.a == a) return &c;
  }
  return nullptr;
}

// The Haply is a device of its own: its own group, beside the mouse and the stylus in the same case, and
// compared with each of them.
TEST(ReportTest, HaplyIsAGroupOfItsOwnComparedWithTheMouseAndTheStylus) {
  std::vector<TrialResult> v = SmallLog();
  for (double t : {2.0, 2.5, 3.0}) v.push_back(Trial("serial", "smooth", "haply", true, t));
  const Report r = ComputeReport(v);
  const ReportGroup* h = Find(r, "serial", "haply", true);
  ASSERT_NE(h, nullptr);
  EXPECT_EQ(h->n, 3);
  EXPECT_NEAR(h->median, 2.5, kTol);
  ASSERT_NE(Find(r, "serial", "stylus", true), nullptr);  // the stylus keeps its own group
  EXPECT_EQ(Find(r, "serial", "stylus", true)->n, 3);
  // serial: mouse vs stylus with force (the paper's), vs haply with force, vs stylus without force; stylus
  // with vs without; stylus vs haply with force. fivebar: mouse vs stylus with force.
  ASSERT_EQ(r.comparisons.size(), 6u);
  int haply_pairs = 0;
  for (const auto& c : r.comparisons) {
    if (c.mechanism != "serial" || c.b != "haply with force") continue;
    ++haply_pairs;
    EXPECT_TRUE(c.a == "mouse" || c.a == "stylus with force") << c.a;
    EXPECT_NEAR(c.median_b, 2.5, kTol);
    EXPECT_NEAR(c.median_a, c.a == "mouse" ? 5.5 : 3.5, kTol);
  }
  EXPECT_EQ(haply_pairs, 2);
  EXPECT_EQ(r.comparisons[0].b, "stylus with force");  // the paper's first, the Haply after it
  EXPECT_TRUE(r.comparisons[0].paper);
}

TEST(ReportTest, MouseAgainstStylusWithAndWithoutForceAndWithAgainstWithout) {
  const Report r = ComputeReport(SmallLog());
  // serial: mouse vs stylus with force, mouse vs stylus without, stylus with vs without; fivebar: mouse vs
  // stylus with force. No pooled "stylus".
  ASSERT_EQ(r.comparisons.size(), 4u);
  const Comparison* serial = FindComparison(r, "serial", "mouse");
  const Comparison* feedback = FindComparison(r, "serial", "stylus with force");
  const Comparison* fivebar = FindComparison(r, "fivebar", "mouse");
  ASSERT_TRUE(serial && feedback && fivebar);
  EXPECT_EQ(serial->b, "stylus with force");
  EXPECT_TRUE(serial->paper);
  EXPECT_NEAR(serial->median_a, 5.5, kTol);
  EXPECT_NEAR(serial->median_b, 3.5, kTol);  // 3, 3.5, 4: the stylus without force (7) is not pooled in
  EXPECT_NEAR(serial->ratio, 5.5 / 3.5, kTol);
  EXPECT_FALSE(serial->test.has_value());
  EXPECT_FALSE(serial->note.empty());
  std::vector<const Comparison*> in_serial;  // in the report's order (fivebar / close sorts first)
  for (const Comparison& c : r.comparisons) {
    if (c.mechanism == "serial") in_serial.push_back(&c);
  }
  ASSERT_EQ(in_serial.size(), 3u);
  EXPECT_EQ(in_serial[0], serial);
  EXPECT_EQ(in_serial[1]->b, "stylus without force");
  EXPECT_FALSE(in_serial[1]->paper);
  EXPECT_EQ(in_serial[2], feedback);
  EXPECT_EQ(feedback->b, "stylus without force");
  EXPECT_EQ(feedback->n_a, 3);
  EXPECT_EQ(feedback->n_b, 1);
  EXPECT_FALSE(feedback->test.has_value());
  for (const Comparison& c : r.comparisons) EXPECT_NE(c.b, "stylus") << c.a;

  // Five mouse times all above five stylus times: U = 25 = n1 n2. Exactly, P(U >= 25) = 1 / C(10, 5) = 1/252
  // and p = 2/252 = 0.0079365; the normal approximation (continuity-corrected) would say z = 2.5067, p = 0.0122.
  ASSERT_TRUE(fivebar->test.has_value());
  EXPECT_TRUE(fivebar->paper);
  EXPECT_EQ(fivebar->test->name, "mann-whitney");
  EXPECT_EQ(fivebar->test->method, "exact");
  EXPECT_NEAR(fivebar->test->statistic, 25.0, kTol);
  EXPECT_NEAR(fivebar->test->z, 2.5067182, kTol);
  EXPECT_NEAR(fivebar->test->p, 2.0 / 252.0, kTol);
  EXPECT_NEAR(fivebar->ratio, 12.0 / 7.0, kTol);
}

// A class of 10, each with one trial per condition and case: the stylus with force clearly faster than the
// mouse, the stylus without force like the mouse. The first comparison of each case is the paper's, mouse
// against stylus with force, significant (all 10 per-participant differences positive: Wilcoxon exact,
// p = 2 / 2^10); mouse against stylus without force is not; nothing is pooled, no mouse is compared with a
// mouse. (The old pooled "mouse against stylus" diluted the effect with the trials without force.)
TEST(ReportTest, ThePapersComparisonComesFirstInEveryCase) {
  std::vector<TrialResult> v;
  for (const char* name : {"smooth", "mode_change"}) {
    for (int i = 0; i < 10; ++i) {
      const std::string who = "p" + std::to_string(i);
      v.push_back(Trial("serial", name, "mouse", true, 10.0 + ((i * 7) % 5) * 0.3, true, who));
      v.push_back(Trial("serial", name, "stylus", false, 10.05 + ((i * 3) % 5) * 0.3, true, who));
      v.push_back(Trial("serial", name, "stylus", true, 7.0 + (i % 4) * 0.2, true, who));
    }
  }
  const Report r = ComputeReport(v);
  ASSERT_EQ(r.comparisons.size(), 6u);  // per case: mouse vs stylus with, vs stylus without; with vs without
  for (const char* name : {"smooth", "mode_change"}) {
    std::vector<const Comparison*> mine;
    for (const Comparison& c : r.comparisons) {
      if (c.case_name == name) mine.push_back(&c);
    }
    ASSERT_EQ(mine.size(), 3u) << name;
    const Comparison& paper = *mine[0];
    EXPECT_TRUE(paper.paper);
    EXPECT_EQ(paper.a, "mouse (pseudo-haptic)");  // recorded with the flag on, as the GUI's default
    EXPECT_EQ(paper.b, "stylus with force");
    ASSERT_TRUE(paper.test.has_value());
    EXPECT_EQ(paper.test->name, "wilcoxon");
    EXPECT_EQ(paper.test->method, "exact");
    EXPECT_NEAR(paper.test->p, 2.0 / 1024.0, kTol);
    EXPECT_EQ(mine[1]->b, "stylus without force");
    ASSERT_TRUE(mine[1]->test.has_value());
    EXPECT_GT(mine[1]->test->p, 0.05);
    EXPECT_FALSE(mine[1]->paper);
    EXPECT_EQ(mine[2]->a, "stylus with force");
    EXPECT_EQ(mine[2]->b, "stylus without force");
    EXPECT_LT(mine[2]->test->p, 0.01);
    for (const Comparison* c : mine) EXPECT_NE(c->b.rfind("mouse", 0), 0u) << c->a << " against " << c->b;
  }
  const std::string text = FormatReport(r);
  EXPECT_NE(text.find("the paper's comparison: mouse (pseudo-haptic) against stylus with force: median"),
            std::string::npos)
      << text;
}

// The mouse renders no force, but with the feedback flag on the servo loop slows its displayed proxy where
// the friction is high (pseudo-haptic): a different condition, compared with the plain mouse by that name,
// never pooled with it and never called "feedback on".
TEST(ReportTest, TheMouseFlagIsThePseudoHapticCueAndIsNamedSo) {
  std::vector<TrialResult> v;
  for (double t : {5.0, 6.0, 7.0, 8.0, 9.0}) {
    v.push_back(Trial("serial", "smooth", "mouse", false, t));
    v.push_back(Trial("serial", "smooth", "mouse", true, t + 0.5));
    v.push_back(Trial("serial", "smooth", "stylus", true, t - 2.5));
  }
  const Report r = ComputeReport(v);
  ASSERT_EQ(r.groups.size(), 3u);
  EXPECT_EQ(r.groups[0].condition, "mouse");
  EXPECT_EQ(r.groups[1].condition, "mouse (pseudo-haptic)");
  EXPECT_EQ(r.groups[2].condition, "stylus with force");
  ASSERT_EQ(r.comparisons.size(), 3u);
  EXPECT_EQ(r.comparisons[0].a, "mouse");  // the paper's mouse first
  EXPECT_EQ(r.comparisons[0].b, "stylus with force");
  EXPECT_TRUE(r.comparisons[0].paper);
  EXPECT_EQ(r.comparisons[1].a, "mouse (pseudo-haptic)");
  EXPECT_EQ(r.comparisons[1].b, "stylus with force");
  EXPECT_FALSE(r.comparisons[1].paper);
  EXPECT_EQ(r.comparisons[2].a, "mouse");
  EXPECT_EQ(r.comparisons[2].b, "mouse (pseudo-haptic)");
  for (const Comparison& c : r.comparisons) EXPECT_EQ(c.a.find("feedback"), std::string::npos) << c.a;
}

TEST(ReportTest, PairedParticipantsUseWilcoxonExactly) {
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
  EXPECT_EQ(r.comparisons[0].test->method, "exact");
  // Differences 1..6, all positive: W+ = 21, the largest of 2^6 = 64 sign patterns: p = 2/64 = 0.03125
  // (the continuity-corrected normal approximation: z = 2.096570, p = 0.0360).
  EXPECT_NEAR(r.comparisons[0].test->statistic, 21.0, kTol);
  EXPECT_NEAR(r.comparisons[0].test->z, 2.0965697, kTol);
  EXPECT_NEAR(r.comparisons[0].test->p, 0.03125, kTol);
}

TEST(ReportTest, ExactMannWhitneyAwayFromTheTail) {
  // a = 1, 2, 4 and b = 3, 5, 6: rank sum of a 7, U = 7 - 6 = 1. Of the C(6, 3) = 20 rank sets, U = 0 and
  // U = 1 happen once each: P(U <= 1) = 2/20, p = 0.2.
  const auto t = MannWhitney({1, 2, 4}, {3, 5, 6});
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->method, "exact");
  EXPECT_NEAR(t->statistic, 1.0, kTol);
  EXPECT_NEAR(t->p, 0.2, kTol);
  // The roles swapped: U = 8, the same p.
  const auto s = MannWhitney({3, 5, 6}, {1, 2, 4});
  ASSERT_TRUE(s.has_value());
  EXPECT_NEAR(s->statistic, 8.0, kTol);
  EXPECT_NEAR(s->p, 0.2, kTol);
}

TEST(ReportTest, ExactSignedRankWithANegativeDifference) {
  // d = 1, -2, 3, 4, 5, 6: W+ = 19, W- = 2. Sign patterns with W- <= 2: {}, {1}, {2}: P = 3/64, p = 6/64.
  const auto t = WilcoxonSignedRank({1, -2, 3, 4, 5, 6});
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->method, "exact");
  EXPECT_NEAR(t->statistic, 19.0, kTol);
  EXPECT_NEAR(t->p, 6.0 / 64.0, kTol);
}

TEST(ReportTest, LargerOrTiedSamplesUseTheNormalApproximation) {
  // 9 against 9, untied, all of a above b: U = 81, mean 40.5, variance 81 * 19 / 12 = 128.25,
  // z = (81 - 40.5 - 0.5) / sqrt(128.25) = 3.532086, p = erfc(z / sqrt 2) = 0.00041229.
  std::vector<double> a, b;
  for (int i = 1; i <= 9; ++i) {
    a.push_back(9.0 + i);
    b.push_back(i);
  }
  const auto big = MannWhitney(a, b);
  ASSERT_TRUE(big.has_value());
  EXPECT_EQ(big->method, "normal");
  EXPECT_NEAR(big->z, 3.5320863, kTol);
  EXPECT_NEAR(big->p, 0.00041229, 1e-7);
  // A zero difference: the exact distribution does not apply; normal, zeros dropped (n = 6).
  const auto zero = WilcoxonSignedRank({0, 1, 2, 3, 4, 5, 6});
  ASSERT_TRUE(zero.has_value());
  EXPECT_EQ(zero->method, "normal");
  EXPECT_EQ(zero->n1, 6);
  EXPECT_NEAR(zero->p, 0.0360317, kTol);
}

TEST(ReportTest, MannWhitneyCorrectsForTies) {
  // a = 1, 2, 2, 3 and b = 2, 3, 4, 5: U = 2.5, ties term 30, z = -1.488351, p = 0.136658 (normal: tied).
  const auto t = MannWhitney({1, 2, 2, 3}, {2, 3, 4, 5});
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->method, "normal");
  EXPECT_NEAR(t->statistic, 2.5, kTol);
  EXPECT_NEAR(t->z, -1.4883514, kTol);
  EXPECT_NEAR(t->p, 0.1366582, kTol);
  EXPECT_FALSE(MannWhitney({}, {1.0}).has_value());
  EXPECT_FALSE(WilcoxonSignedRank({0.0, 0.0}).has_value());
}

TEST(ReportTest, QuantilesInterpolateLinearly) {
  EXPECT_EQ(Quantile({}, 0.5), 0.0);
  EXPECT_EQ(Quantile({7}, 0.25), 7.0);
  EXPECT_NEAR(Quantile({1, 2, 3, 4, 5}, 0.25), 2.0, kTol);  // position 1
  EXPECT_NEAR(Quantile({10, 20}, 0.75), 17.5, kTol);        // position 0.75
  EXPECT_NEAR(Quantile({3, 1, 2}, 1.0), 3.0, kTol);
}

TEST(ReportTest, ScenesAreGroupedByFileName) {
  TrialResult a = Trial("serial", "smooth", "mouse", true, 4.0), b = a;
  a.scene = "scenes/default.toml";
  b.scene = "/work/kinhaptics/scenes/default.toml";
  TrialResult gui = a;
  gui.scene = "<default>";  // the GUI's name for the built-in default scene, scenes/default.toml compiled in
  const Report r = ComputeReport({a, b, gui});
  ASSERT_EQ(r.groups.size(), 1u);
  EXPECT_EQ(r.groups[0].scene, "default.toml");
  EXPECT_EQ(r.groups[0].n, 3);
}

TEST(ReportTest, MedianOfEvenAndOddCounts) {
  EXPECT_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_EQ(Median({4, 1, 3, 2}), 2.5);
  EXPECT_EQ(Median({}), 0.0);
}

TEST(ReportTest, FormatShowsEveryGroupAndTheComparison) {
  const std::string text = FormatReport(ComputeReport(SmallLog()));
  EXPECT_NE(text.find("case s.toml  serial / smooth  (kinematic)"), std::string::npos) << text;
  EXPECT_NE(text.find("case s.toml  fivebar / close  (kinematic)"), std::string::npos) << text;
  EXPECT_NE(text.find("5.500"), std::string::npos) << text;  // the mouse median
  EXPECT_NE(text.find("the paper's comparison: mouse against stylus with force: median 5.500 s (n 4) vs 3.500 s (n "
                      "3), ratio 1.571"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("mann-whitney U 25.0, z 2.507, p 0.0079 (exact)"), std::string::npos) << text;
  EXPECT_EQ(FormatReport(ComputeReport({})), "no trials\n");
}

// With 1,000 or more trials and times of 1,000 s or more, every cell stays apart: each table line splits
// into as many fields as its header.
TEST(ReportTest, ColumnsStayApartForLargeCountsAndTimes) {
  std::vector<TrialResult> v;
  for (int i = 0; i < 17500; ++i) v.push_back(Trial("serial", "smooth", "mouse", true, 2322.078 + (i % 3) * 1e-4));
  v.push_back(Trial("serial", "smooth", "stylus", true, 0.0002));
  const std::string text = FormatReport(ComputeReport(v));
  std::istringstream lines(text);
  std::string line;
  std::size_t header_fields = 0;
  int table_rows = 0;
  while (std::getline(lines, line)) {
    // The condition's name (words with spaces) first: the rest of a row splits into the header's fields.
    std::string rest = line;
    for (const char* name : {"mouse (pseudo-haptic)", "stylus with force"}) {
      const std::string lead = std::string("  ") + name + "  ";
      if (rest.rfind(lead, 0) == 0) rest = rest.substr(lead.size());
    }
    std::istringstream fields(rest);
    std::vector<std::string> f;
    for (std::string w; fields >> w;) f.push_back(w);
    if (!f.empty() && f[0] == "condition") header_fields = f.size() - 1;
    if (rest != line && f.size() > 1 && (f[1] == "on" || f[1] == "off")) {
      EXPECT_EQ(f.size(), header_fields) << line;
      ++table_rows;
    }
  }
  EXPECT_EQ(table_rows, 2) << text;
  EXPECT_NE(text.find("17500  17500"), std::string::npos) << text;
  EXPECT_NE(text.find("2322.078"), std::string::npos) << text;
}

TEST(ReportTest, CsvAndJsonCarryTheSameNumbers) {
  const Report r = ComputeReport(SmallLog());
  const std::string csv = FormatReportCsv(r);
  EXPECT_EQ(
      csv.rfind("scene,mechanism,case,behaviour,condition,device,force_feedback,trials,n,participants,median_s,", 0),
      0u);
  EXPECT_NE(csv.find("s.toml,serial,smooth,kinematic,mouse,mouse,0,5,4,0,5.5,4.75,6.75,2,6,"), std::string::npos)
      << csv;
  EXPECT_NE(csv.find("s.toml,fivebar,close,kinematic,1,mouse,stylus with force,5,5,12,7,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("mann-whitney,exact,25,"), std::string::npos) << csv;
  const auto j = nlohmann::json::parse(FormatReportJson(r));
  ASSERT_EQ(j["groups"].size(), r.groups.size());
  ASSERT_EQ(j["comparisons"].size(), 4u);
  bool found = false;
  for (const auto& c : j["comparisons"]) {
    if (c["mechanism"] == "fivebar") {
      found = true;
      EXPECT_EQ(c["test"]["method"], "exact");
      EXPECT_TRUE(c["paper"].get<bool>());
      EXPECT_NEAR(c["test"]["p"].get<double>(), 2.0 / 252.0, kTol);
    }
  }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace kinhaptics::evaluation
