// Tests scenes/src/cli_report.cpp through the headless binary: the tables on stdout, the plot, bad input.
#include <gtest/gtest.h>

#include "kinhaptics/scenes/results.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

TEST(CliReportTest, PrintsTheTablesAndDrawsThePlot) {
  test::TempPath results("r.csv"), png("r.png");
  for (double t : {4.0, 5.0, 6.0}) {
    TrialResult r;
    r.scene = "s.toml";
    r.mechanism = "serial";
    r.case_name = "smooth";
    r.device = "mouse";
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
  EXPECT_NE(p.out.find("mouse   on             3  3     5.000  4.500  5.500   5.000  1.000"), std::string::npos) << p.out;
  EXPECT_EQ(test::ReadFile(png.str()).substr(1, 3), "PNG");
  const test::Process err = test::RunHeadless("report '" + results.str() + "'", true);
  EXPECT_NE(err.out.find("row cut short"), std::string::npos) << err.out;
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
  EXPECT_NE(all.out.find("s.toml,serial,smooth,kinematic,mouse,1,3,3,2,6,"), std::string::npos) << all.out;
  const test::Process p1 = test::RunHeadless("report " + files + " --participant p1 --format csv", false);
  EXPECT_NE(p1.out.find("s.toml,serial,smooth,kinematic,mouse,1,2,2,1,6,"), std::string::npos) << p1.out;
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

TEST(CliReportTest, MissingOrForeignFileIsBadInput) {
  EXPECT_EQ(test::RunHeadless("report /nonexistent/r.csv", true).exit_code, 2);
  test::TempPath foreign("f.csv");
  test::WriteFile(foreign.str(), "a,b\n1,2\n");
  const test::Process p = test::RunHeadless("report '" + foreign.str() + "'", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.out.find("not a kinhaptics results file"), std::string::npos) << p.out;
}

}  // namespace
}  // namespace kinhaptics::scenes
