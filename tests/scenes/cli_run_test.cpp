// Tests scenes/src/cli_run.cpp through the headless binary: malformed scenes give one line and exit 2,
// a good run prints the JSON summary and appends to the results log.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "kinhaptics/scenes/results.h"
#include "test_util.h"

namespace kinhaptics::scenes {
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
                      Malformed{"cannot_assemble.toml", "2:1: fivebar: fivebar lengths"},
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
  EXPECT_EQ(p.out, "/nonexistent/scene.toml:0:0: file: cannot be opened\n");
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
  const test::Process m = test::RunHeadless("map serial --lengths 0.2,0.15 --layer index --size 64 --out " + full.str(), true);
  EXPECT_EQ(m.exit_code, 1);
  EXPECT_NE(m.out.find(full.str() + ": cannot write the PNG: No space left on device"), std::string::npos) << m.out;
}

TEST(CliRunTest, AFolderIsNotASceneFile) {
  const test::Process p = test::RunHeadless("run '" + std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "'", true);
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.out.find("is a folder, not a scene file"), std::string::npos) << p.out;
}

TEST(CliRunTest, JsonTraceAndResultsFromOneRun) {
  const std::string scene = std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml";
  test::TempPath trace("trace.csv"), results("results.csv");
  const test::Process p = test::RunHeadless("run '" + scene + "' --mechanism fivebar --case smooth --json - --trace '" +
                                                trace.str() + "' --results '" + results.str() +
                                                "' --participant p07 --quiet",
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
}  // namespace kinhaptics::scenes
