// Tests cli/src/cli_report.cpp through the headless binary: the tables on stdout, the plot, bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "kinhaptics/evaluation/results.h"
#include "test_util.h"

namespace kinhaptics::cli {
using evaluation::AppendResult;
using evaluation::FormatResultRow;
using evaluation::ResultsHeader;
using evaluation::TrialResult;
namespace {

TEST(CliReportTest, PrintsTheTablesAndDrawsThePlot) {
  test::TempPath results("r.csv"), png("r.png");
  for (double t : {4.0, 5.0, 6.0}) {
    TrialResult r;
    r.timestamp = "2026-12-13T10:00:00Z";  // the reader drops a row without a valid time, behaviour, ...
    r.scene = "s.toml";
    r.mechanism = "serial";
    r.case_name = "smooth";
    r.device = "mouse";
    r.behaviour = "kinematic";
    r.reached = true;
    r.time_s = t;
    ASSERT_FALSE(AppendResult(results.str(), r).has_value());
  }
  // A crash mid-row: the report still reads the three complete rows (and says what it dropped).
  std::string text = test::ReadFile(results.str()) + "2026-12-13T10:00:00Z,p,s.toml,smo";
  test::WriteFile(results.str(), text);
  const test::Process p = test::RunHeadless("report '" + results.str() + "' --plot '" + png.str() + "'", false);
  ASSERT_EQ(p.exit_code, 0) << p.out;
  EXPECT_NE(p.out.find("case s.toml  serial / smooth"), std::string::npos) << p.out;
  // The mouse with the flag on (TrialResult's default): the pseudo-haptic mouse.
  EXPECT_NE(p.out.find("  mouse (pseudo-haptic)  mouse   on             3  3     5.000  4.500  5.500   5.000  1.000"),
            std::string::npos)
      << p.out;
  EXPECT_EQ(test::ReadFile(png.str()).substr(1, 3), "PNG");
  const test::Process err = test::RunHeadless("report '" + results.str() + "'", true);
  EXPECT_NE(err.out.find("row cut short"), std::string::npos) << err.out;
}

// The trials column of the (only) table's mouse row, -1 when there is none.
int MouseTrials(const std::string& report) {
  const std::string lead = "\n  mouse (pseudo-haptic) ";
  const std::size_t at = report.find(lead);
  if (at == std::string::npos) return -1;
  std::istringstream row(report.substr(at + lead.size()));
  std::string device, feedback;
  int trials = -1;
  row >> device >> feedback >> trials;
  return trials;
}

// After a row cut at every byte by a crash, `run --results`-style appends keep every trial: the report
// counts the three complete rows, the cut one only when it was whole, and the new one.
TEST(CliReportTest, CountsEveryCompleteRowAndTheNewOneAfterARowCutAtEveryByte) {
  auto row = [](double t) {
    TrialResult r;
    r.timestamp = "2026-12-13T10:00:00Z";  // the reader drops a row without a valid time, behaviour, ...
    r.scene = "s.toml";
    r.mechanism = "serial";
    r.case_name = "smooth";
    r.device = "mouse";
    r.behaviour = "kinematic";
    r.reached = true;
    r.time_s = t;
    return r;
  };
  std::string before = ResultsHeader() + "\n";
  for (double t : {4.0, 5.0, 6.0}) before += FormatResultRow(row(t)) + "\n";
  const std::string cut_row = FormatResultRow(row(8.0)) + "\n";
  for (std::size_t cut = 0; cut <= cut_row.size(); ++cut) {
    test::TempPath results("cut.csv");
    test::WriteFile(results.str(), before + cut_row.substr(0, cut));
    ASSERT_FALSE(AppendResult(results.str(), row(7.0)).has_value());
    const test::Process p = test::RunHeadless("report '" + results.str() + "'", false);
    ASSERT_EQ(p.exit_code, 0) << p.out;
    EXPECT_EQ(MouseTrials(p.out), cut + 1 >= cut_row.size() ? 5 : 4) << "cut after " << cut << " bytes\n" << p.out;
  }
}

// A class: one results file per machine, read together and filtered by participant and date.
TEST(CliReportTest, SeveralFilesAndFilters) {
  test::TempPath a("a.csv"), b("b.csv");
  auto add = [](const std::string& file, const std::string& who, const std::string& when, double t) {
    TrialResult r;
    r.timestamp = when;
    r.participant = who;
    r.scene = "s.toml";
    r.mechanism = "serial";
    r.case_name = "smooth";
    r.device = "mouse";
    r.behaviour = "kinematic";
    r.reached = true;
    r.time_s = t;
    ASSERT_FALSE(AppendResult(file, r).has_value());
  };
  add(a.str(), "p1", "2026-12-01T09:00:00Z", 4);
  add(a.str(), "p2", "2026-12-14T09:00:00Z", 6);
  add(b.str(), "p1", "2026-12-14T10:00:00Z", 8);
  const std::string files = "'" + a.str() + "' '" + b.str() + "'";
  const test::Process all = test::RunHeadless("report " + files + " --format csv", false);
  ASSERT_EQ(all.exit_code, 0) << all.out;
  EXPECT_NE(all.out.find("s.toml,serial,smooth,kinematic,mouse (pseudo-haptic),mouse,1,3,3,2,6,"), std::string::npos)
      << all.out;
  const test::Process p1 = test::RunHeadless("report " + files + " --participant p1 --format csv", false);
  EXPECT_NE(p1.out.find("s.toml,serial,smooth,kinematic,mouse (pseudo-haptic),mouse,1,2,2,1,6,"), std::string::npos)
      << p1.out;
  const test::Process since = test::RunHeadless("report " + files + " --since 2026-12-14 --format json", false);
  EXPECT_NE(since.out.find("\"trials\": 2"), std::string::npos) << since.out;
  EXPECT_NE(since.out.find("\"median_s\": 7.0"), std::string::npos) << since.out;
  // The same file twice, a bad date, a bad format: bad input, one line.
  for (const std::string& bad : {"report '" + a.str() + "' '" + a.str() + "'", "report " + files + " --since 2026-1-4",
                                 "report " + files + " --format xml", "report " + files + " --plot p.jpg"}) {
    const test::Process e = test::RunHeadless(bad, true);
    EXPECT_EQ(e.exit_code, 2) << bad;
    EXPECT_EQ(std::count(e.out.begin(), e.out.end(), '\n'), 1) << bad << ": " << e.out;
  }
}

// A hand-made results file (tests/scenes/data/report_hand.csv) and the numbers worked out by hand.
TEST(CliReportTest, HandMadeFileGivesTheHandWorkedNumbers) {
  const test::Process p = test::RunHeadless(
      std::string("report '") + KINHAPTICS_SCENES_TEST_DATA + "/report_hand.csv' --format json", false);
  ASSERT_EQ(p.exit_code, 0) << p.out;
  const auto j = nlohmann::json::parse(p.out);
  // The runner's "scenes/default.toml", the GUI's "<default>" and "default.toml" are one scene.
  ASSERT_EQ(j["groups"].size(), 4u) << p.out;
  for (const auto& g : j["groups"]) EXPECT_EQ(g["scene"], "default.toml");
  const auto group = [&](const std::string& mech, const std::string& device) {
    for (const auto& g : j["groups"]) {
      if (g["mechanism"] == mech && g["device"] == device) return g;
    }
    return nlohmann::json();
  };
  // fivebar / close, mouse 10..14 s: median 12, quartiles 11 and 13 (positions 1 and 3 of 0..4).
  EXPECT_EQ(group("fivebar", "mouse")["median_s"], 12.0);
  EXPECT_EQ(group("fivebar", "mouse")["q1_s"], 11.0);
  EXPECT_EQ(group("fivebar", "mouse")["q3_s"], 13.0);
  EXPECT_EQ(group("fivebar", "stylus")["index_min"], 0.1);
  EXPECT_EQ(group("fivebar", "stylus")["force_max_n"], 1.4);
  // serial / smooth, stylus 2, 3, 4, 5, 5 reached (the 30 s trial did not): median 4, q1 3, q3 5, IQR 2.
  const auto s = group("serial", "stylus");
  EXPECT_EQ(s["trials"], 6);
  EXPECT_EQ(s["n"], 5);
  EXPECT_EQ(s["median_s"], 4.0);
  EXPECT_EQ(s["iqr_s"], 2.0);
  for (const auto& c : j["comparisons"]) {
    EXPECT_TRUE(c["paper"].get<bool>()) << c;
    if (c["mechanism"] == "fivebar") {
      // All five mouse times above the five stylus times: U = 25, exact p = 2 / C(10, 5) = 2/252.
      EXPECT_EQ(c["test"]["method"], "exact");
      EXPECT_EQ(c["test"]["statistic"], 25.0);
      EXPECT_NEAR(c["test"]["p"].get<double>(), 2.0 / 252.0, 1e-12);
    } else {
      // Mouse 1, 2, 2, 3, 4 against the stylus with force 2, 3, 4, 5, 5: tied, so normal. Ranks of the mouse 1, 3,
      // 3, 5.5, 7.5 (sum 20): U = 5; ties 3, 2, 2, 2 give 42; var = 25/12 (11 - 42/90) = 21.9444; z = (5 - 12.5 + 0.5)
      // / sqrt(var) = -1.494293, p = 0.135099.
      EXPECT_EQ(c["test"]["method"], "normal");
      EXPECT_EQ(c["test"]["statistic"], 5.0);
      EXPECT_NEAR(c["test"]["z"].get<double>(), -1.494293, 1e-6);
      EXPECT_NEAR(c["test"]["p"].get<double>(), 0.135099, 1e-6);
    }
  }
  // Per case the mouse (with the flag on: pseudo-haptic) against the stylus with force, the paper's.
  EXPECT_EQ(j["comparisons"].size(), 2u);
}

TEST(CliReportTest, MissingOrForeignFileIsBadInput) {
  EXPECT_EQ(test::RunHeadless("report /nonexistent/r.csv", true).exit_code, 2);
  test::TempPath foreign("f.csv");
  test::WriteFile(foreign.str(), "a,b\n1,2\n");
  const test::Process p = test::RunHeadless("report '" + foreign.str() + "'", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.out.find("not a kinhaptics results file"), std::string::npos) << p.out;
}

}  // namespace
}  // namespace kinhaptics::cli
