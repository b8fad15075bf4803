// Tests scenes/src/cli_report.cpp through the headless binary: the tables on stdout, the plot, bad input.
#include <gtest/gtest.h>

#include <sstream>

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
  EXPECT_NE(p.out.find("mouse    on             3   3    5.000    5.000   1.000"), std::string::npos) << p.out;
  EXPECT_EQ(test::ReadFile(png.str()).substr(1, 3), "PNG");
  const test::Process err = test::RunHeadless("report '" + results.str() + "'", true);
  EXPECT_NE(err.out.find("row cut short"), std::string::npos) << err.out;
}

// The trials column of the (only) table's mouse row, -1 when there is none.
int MouseTrials(const std::string& report) {
  const std::size_t at = report.find("\n  mouse ");
  if (at == std::string::npos) return -1;
  std::istringstream row(report.substr(at + 1));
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
    r.scene = "s.toml";
    r.mechanism = "serial";
    r.case_name = "smooth";
    r.device = "mouse";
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
    EXPECT_EQ(MouseTrials(p.out), cut == cut_row.size() ? 5 : 4) << "cut after " << cut << " bytes\n" << p.out;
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
