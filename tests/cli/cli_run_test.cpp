// Tests cli/src/cli_run.cpp through the headless binary: malformed scenes give one line and exit 2,
// a good run prints the JSON summary and appends to the results log.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <nlohmann/json.hpp>

#include <cstdio>

#include "kinhaptics/evaluation/results.h"
#include "test_util.h"

namespace kinhaptics::cli {
using evaluation::ReadResults;
using evaluation::ResultsFile;
namespace {

struct Malformed {
  const char* file;
  const char* prefix;  // the start of the expected line after "PATH:"
};

class MalformedSceneTest : public ::testing::TestWithParam<Malformed> {};

TEST_P(MalformedSceneTest, GivesOneLineAndExitTwo) {
  const std::string path = std::string(KINHAPTICS_SCENES_TEST_DATA) + "/" + GetParam().file;
  const test::Process p = test::RunHeadless("run '" + path + "' --quiet", true);
  EXPECT_EQ(p.exit_code, 2) << p.out;
  ASSERT_FALSE(p.out.empty());
  EXPECT_EQ(std::count(p.out.begin(), p.out.end(), '\n'), 1) << p.out;
  EXPECT_EQ(p.out.back(), '\n');
  const std::string expected = path + ":" + GetParam().prefix;
  EXPECT_EQ(p.out.rfind(expected, 0), 0u) << "got:      " << p.out << "expected: " << expected;
}

INSTANTIATE_TEST_SUITE_P(
    DataFiles, MalformedSceneTest,
    ::testing::Values(Malformed{"syntax_error.toml", "2:8: syntax: "},
                      Malformed{"wrong_type.toml", "3:6: serial.l1: expected a number [m] (got \"long\")"},
                      Malformed{"unknown_key.toml", "4:1: serial.lenght2: unknown key"},
                      Malformed{"negative_length.toml", "3:6: fivebar.l3: must be > 0 [m] (got -0.16)"},
                      Malformed{"friction_order.toml", "3:38: simulation.friction.f2: needs 0 <= f2 < f1 <= 1"},
                      Malformed{"cannot_assemble.toml", "2:1: fivebar: fivebar.l0 to fivebar.l4"},
                      Malformed{"target_outside.toml", "6:10: case[0].target: outside the workspace"},
                      Malformed{"bad_mechanism.toml", "4:13: case[0].mechanism: expected \"serial\" or \"fivebar\""},
                      Malformed{"missing_name.toml", "2:1: case[0]: missing required key \"name\""},
                      Malformed{"wrong_point_size.toml", "5:10: case[0].origin: expected 2 numbers"},
                      Malformed{"duplicate_key.toml", "4:6: syntax: "},
                      Malformed{"same_mode_change.toml", "7:15: case[0].mode_change: the new mode equals"},
                      Malformed{"binary.toml", "1:1: syntax: "}),
    [](const auto& param_info) {
      std::string n = param_info.param.file;
      return n.substr(0, n.find('.'));
    });

TEST(CliRunTest, MissingSceneFileIsBadInput) {
  const test::Process p = test::RunHeadless("run /nonexistent/scene.toml --quiet", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_EQ(p.out, "/nonexistent/scene.toml:0:0: file: cannot be opened: No such file or directory\n");
}

TEST(CliRunTest, UnknownCaseIsBadInputOnOneLine) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml";
  const test::Process p = test::RunHeadless("run '" + scene + "' --case nope --quiet", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_EQ(std::count(p.out.begin(), p.out.end(), '\n'), 1) << p.out;
  EXPECT_NE(p.out.find("--case: no case named 'nope'"), std::string::npos) << p.out;
}

TEST(CliRunTest, BadFlagValueIsBadInput) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml";
  EXPECT_EQ(test::RunHeadless("run '" + scene + "' --behaviour fast", true).exit_code, 2);
  EXPECT_EQ(test::RunHeadless("run '" + scene + "' --device mouse", true).exit_code, 2);
  EXPECT_EQ(test::RunHeadless("run '" + scene + "' --timeout -1", true).exit_code, 2);
  EXPECT_EQ(test::RunHeadless("run '" + scene + "' --timeout nan", true).exit_code, 2);
  // Long enough that the tick count would overflow an int: refused, not a silent zero-tick "timeout".
  const test::Process p = test::RunHeadless("run '" + scene + "' --timeout 2147484", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.out.find("--timeout: expected seconds in (0, 1e6], got '2147484'"), std::string::npos) << p.out;
}

// Writing fails: exit 1 with the reason, whichever output it is (a full disk: /dev/full). An empty path is a
// malformed flag: exit 2.
TEST(CliRunTest, OutputsThatCannotBeWrittenExitOneAndEmptyPathsTwo) {
  const std::string scene = "'" + std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml' --quiet";
  EXPECT_EQ(test::RunHeadless("run " + scene + " --json /dev/full", true).exit_code, 1);
  EXPECT_EQ(test::RunHeadless("run " + scene + " --trace /dev/full", true).exit_code, 1);
  const test::Process t = test::RunHeadless("run " + scene + " --trace /nonexistent-dir/t.csv", true);
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_NE(t.out.find("/nonexistent-dir/t.csv: No such file or directory"), std::string::npos) << t.out;
  EXPECT_EQ(test::RunHeadless("run " + scene + " --trace ''", true).exit_code, 2);
  EXPECT_EQ(test::RunHeadless("run " + scene + " --json ''", true).exit_code, 2);
  // The figure's format follows the extension: a full disk is a .png link to /dev/full.
  test::TempPath full("full.png");
  std::filesystem::create_symlink("/dev/full", full.str());
  const test::Process m =
      test::RunHeadless("map serial --lengths 0.2,0.15 --layer index --size 64 --out " + full.str(), true);
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.out.find(full.str() + ": cannot write the PNG: No space left on device"), std::string::npos) << m.out;
}

TEST(CliRunTest, AFolderIsNotASceneFile) {
  const test::Process p = test::RunHeadless("run '" + std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "'", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.out.find("is a folder, not a scene file"), std::string::npos) << p.out;
}

// A FIFO or a device as the scene, the results log or the report's input: one line, exit 2, at once (these
// once hung: /dev/zero made `run` grow to 510 MB in 6 s).
TEST(CliRunTest, SpecialFilesAreRefusedAtOnce) {
  const test::TempPath fifo("in.fifo");
  ASSERT_EQ(::mkfifo(fifo.str().c_str(), 0600), 0);
  const std::string scene = "'" + std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml' --quiet";
  for (const std::string& path :
       {fifo.str(), std::string("/dev/zero"), std::string("/dev/urandom"), std::string("/dev/full")}) {
    const test::Process run = test::RunHeadless("run '" + path + "' --quiet", true, 20);
    EXPECT_EQ(run.exit_code, 2) << path << ": " << run.out;
    EXPECT_EQ(run.out.rfind(path + ":0:0: file: is a ", 0), 0u) << run.out;
    const test::Process report = test::RunHeadless("report '" + path + "'", true, 20);
    EXPECT_EQ(report.exit_code, 2) << path << ": " << report.out;
    EXPECT_NE(report.out.find(", not a results file"), std::string::npos) << report.out;
    // Refused before the run: a trial that could not be recorded is not run.
    const test::Process results = test::RunHeadless("run " + scene + " --results '" + path + "'", true, 20);
    EXPECT_EQ(results.exit_code, 2) << path << ": " << results.out;
    EXPECT_NE(results.out.find("--results: " + path + ": is a "), std::string::npos) << results.out;
  }
}

TEST(CliRunTest, AnEmptyCaseNameIsRefused) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml";
  const test::Process p = test::RunHeadless("run '" + scene + "' --case '' --quiet", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.out.find("--case: expected a case name, got ''"), std::string::npos) << p.out;
}

TEST(CliRunTest, WriteFailuresSayWhy) {
  const std::string scene = "'" + std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml' --quiet";
  const test::Process j = test::RunHeadless("run " + scene + " --json /dev/full", true);
  EXPECT_EQ(j.exit_code, 1);
  EXPECT_EQ(j.out, "kinhaptics: --json: cannot write /dev/full: No space left on device\n");
  const test::Process t = test::RunHeadless("run " + scene + " --trace /dev/full", true);
  EXPECT_EQ(t.exit_code, 1);
  EXPECT_EQ(t.out, "kinhaptics: --trace: writing /dev/full failed: No space left on device\n");
  const test::Process s = test::RunHeadless("run /nonexistent/s.toml", true);
  EXPECT_EQ(s.out, "/nonexistent/s.toml:0:0: file: cannot be opened: No such file or directory\n");
}

// speed = 1e-300 with timeout = 1e6 once ran for 19 minutes of wall time: the speed is bounded at load.
TEST(CliRunTest, AHandTooSlowToArriveIsRefusedWithTheBound) {
  const test::TempPath file("slow.toml");
  test::WriteFile(file.str(), "[runner]\nspeed = 1e-300\ntimeout = 1e6\n");
  const test::Process p = test::RunHeadless("run '" + file.str() + "' --quiet", true, 20);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_EQ(p.out, file.str() + ":2:9: runner.speed: must be in [0.0001, 10] [m/s] (got 1e-300)\n");
}

int CountLines(const std::string& text) { return static_cast<int>(std::count(text.begin(), text.end(), '\n')); }

// --trace-every N keeps one row in N; --trace-max-mb stops the trace at whole rows below the cap, says so,
// and the run (its summary, its results row) goes on to its end.
TEST(CliRunTest, TraceCanBeThinnedAndCapped) {
  const std::string scene = "'" + std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml' --quiet";
  const test::TempPath full("full.csv"), thin("thin.csv"), capped("capped.csv"), js("s.json");
  ASSERT_EQ(
      test::RunHeadless("run " + scene + " --trace '" + full.str() + "' --json '" + js.str() + "'", true).exit_code, 0);
  const auto summary = nlohmann::json::parse(test::ReadFile(js.str()));
  const int ticks = summary["ticks"].get<int>();
  const std::string all = test::ReadFile(full.str());
  EXPECT_EQ(CountLines(all), ticks + 1);
  ASSERT_EQ(test::RunHeadless("run " + scene + " --trace '" + thin.str() + "' --trace-every 10", true).exit_code, 0);
  const std::string tenth = test::ReadFile(thin.str());
  EXPECT_EQ(CountLines(tenth), (ticks + 9) / 10 + 1);
  // Row k of the thinned trace is row 10 k of the full one.
  std::istringstream a(all), b(tenth);
  std::string la, lb;
  for (int row = 0; std::getline(b, lb); ++row) {
    for (int skip = row <= 1 ? 1 : 10; skip > 0; --skip) std::getline(a, la);
    ASSERT_EQ(lb, la) << "thinned row " << row;
  }
  ASSERT_GT(all.size(), std::size_t{1} << 20) << "the default run is too short to show the cap";
  const test::Process p =
      test::RunHeadless("run " + scene + " --trace '" + capped.str() + "' --trace-max-mb 1 --json -", false);
  ASSERT_EQ(p.exit_code, 0) << p.out;
  const std::string cut = test::ReadFile(capped.str());
  EXPECT_LE(cut.size(), std::size_t{1} << 20);
  EXPECT_GT(cut.size(), (std::size_t{1} << 20) - 4096);
  EXPECT_EQ(cut, all.substr(0, cut.size()));  // whole rows, the same as the full trace's start
  EXPECT_EQ(cut.back(), '\n');
  EXPECT_EQ(nlohmann::json::parse(p.out)["ticks"], ticks);  // the run went on to its end
  const test::Process e = test::RunHeadless("run " + scene + " --trace '" + capped.str() + "' --trace-max-mb 1", true);
  EXPECT_NE(
      e.out.find("stopped at the 1 MiB cap (--trace-max-mb) after " + std::to_string(CountLines(cut) - 1) + " rows"),
      std::string::npos)
      << e.out;
  EXPECT_EQ(test::RunHeadless("run " + scene + " --trace-every 0", true).exit_code, 2);
}

TEST(CliRunTest, JsonTraceAndResultsFromOneRun) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml";
  test::TempPath trace("trace.csv"), results("results.csv");
  const test::Process p =
      test::RunHeadless("run '" + scene + "' --mechanism fivebar --case smooth --json - --trace '" + trace.str() +
                            "' --results '" + results.str() + "' --participant p07 --quiet",
                        false);
  ASSERT_EQ(p.exit_code, 0) << p.out;
  const auto j = nlohmann::json::parse(p.out);
  EXPECT_EQ(j["mechanism"], "fivebar");
  EXPECT_EQ(j["case"], "smooth");
  EXPECT_EQ(j["reached"], true);
  const std::string t = test::ReadFile(trace.str());
  EXPECT_EQ(static_cast<std::uint64_t>(std::count(t.begin(), t.end(), '\n')), j["ticks"].get<std::uint64_t>() + 1);
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(results.str(), &rf).has_value());
  ASSERT_EQ(rf.rows.size(), 1u);
  EXPECT_EQ(rf.rows[0].participant, "p07");
  EXPECT_EQ(rf.rows[0].time_s, j["time_s"].get<double>());
}

TEST(CliRunTest, QuietRunWritesNothingToStderr) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml";
  const test::Process quiet =
      test::RunHeadless("run '" + scene + "' --mechanism serial --case smooth --quiet --json /dev/null", true);
  EXPECT_EQ(quiet.exit_code, 0);
  EXPECT_EQ(quiet.out, "");
}

}  // namespace
}  // namespace kinhaptics::cli
