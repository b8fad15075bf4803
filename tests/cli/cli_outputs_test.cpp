// Tests the one check every verb runs before it does anything (cli/src/output_paths.cpp): no output names an
// input or another output of the same command, compared by file identity after following links, and no
// output replaces a results file unless --force. Each refusal exits 2 naming both flags and changes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "kinhaptics/evaluation/results.h"
#include "test_util.h"

namespace kinhaptics::cli {
using evaluation::FormatResultRow;
using evaluation::ReadResults;
using evaluation::ResultsFile;
using evaluation::ResultsHeader;
using evaluation::TrialResult;
namespace {

std::string Q(const std::string& path) { return "'" + path + "'"; }

// A results file with two recorded trials.
std::string TwoTrials() {
  TrialResult r;
  r.timestamp = "2026-12-13T10:00:00Z";
  r.scene = "s.toml";
  r.case_name = "smooth";
  r.mechanism = "serial";
  r.device = "scripted";
  r.behaviour = "kinematic";
  r.reached = true;
  r.time_s = 3;
  return ResultsHeader() + "\n" + FormatResultRow(r) + "\n" + FormatResultRow(r) + "\n";
}

struct Refusal {
  std::string args;   // after the binary
  std::string names;  // what the one line must say
};

// Each command is refused with exit 2 before it runs, and every file it named is as it was.
void ExpectRefused(const Refusal& r, const std::vector<std::pair<std::string, std::string>>& files) {
  SCOPED_TRACE(r.args);
  const test::Process p = test::RunHeadless(r.args, true, 20);
  EXPECT_EQ(p.exit_code, 2) << p.out;
  EXPECT_NE(p.out.find(r.names), std::string::npos) << p.out;
  EXPECT_EQ(std::count(p.out.begin(), p.out.end(), '\n'), 1) << p.out;
  for (const auto& [path, content] : files) EXPECT_EQ(test::ReadFile(path), content) << path << " was changed";
}

TEST(CliOutputsTest, NoOutputOverwritesAnInputOrTheResults) {
  const test::TempPath scene("scene.toml"), results("results.csv"), png_results("results.png"), link("link.csv"),
      script("script.png"), scene_png("scene.png");
  const std::string scene_text = test::ReadFile(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml");
  test::WriteFile(scene.str(), scene_text);
  test::WriteFile(scene_png.str(), scene_text);
  test::WriteFile(results.str(), TwoTrials());
  test::WriteFile(png_results.str(), TwoTrials());
  test::WriteFile(script.str(), "wait 0.1\n");
  std::filesystem::create_symlink(results.str(), link.str());
  const std::vector<std::pair<std::string, std::string>> files = {{scene.str(), scene_text},
                                                                  {results.str(), TwoTrials()},
                                                                  {png_results.str(), TwoTrials()},
                                                                  {script.str(), "wait 0.1\n"},
                                                                  {scene_png.str(), scene_text}};
  const std::string s = Q(scene.str()), r = Q(results.str());
  const Refusal refusals[] = {
      {"run " + s + " --results " + r + " --trace " + r, "--trace and --results name the same file"},
      {"run " + s + " --results " + r + " --json " + r, "--json and --results name the same file"},
      {"run " + s + " --results " + r + " --trace " + Q(link.str()), "--trace and --results name the same file"},
      {"run " + s + " --json " + r, "--json: " + results.str() + " is a results file"},
      {"run " + s + " --trace " + Q(link.str()), "--trace: " + link.str() + " is a results file"},
      {"run " + s + " --json " + s, "scene and --json name the same file"},
      {"run " + s + " --trace " + s, "scene and --trace name the same file"},
      {"run " + s + " --results " + s, "scene and --results name the same file"},
      {"compare " + s + " --json " + s, "scene and --json name the same file"},
      {"compare " + s + " --json " + r, "--json: " + results.str() + " is a results file"},
      {"compare " + Q(scene_png.str()) + " --plot " + Q(scene_png.str()), "scene and --plot name the same file"},
      {"report " + Q(png_results.str()) + " --plot " + Q(png_results.str()), "and --plot name the same file"},
      {"gui " + Q(scene_png.str()) + " --screenshot " + Q(scene_png.str()),
       "scene and --screenshot name the same file"},
      {"gui --script " + Q(script.str()) + " --screenshot " + Q(script.str()),
       "--script and --screenshot name the same file"},
      {"gui --results " + Q(png_results.str()) + " --screenshot " + Q(png_results.str()),
       "--screenshot and --results name the same file"},
  };
  for (const Refusal& x : refusals) ExpectRefused(x, files);
}

// Outputs that do not exist yet are compared by their canonical path: ./T and T are one file.
TEST(CliOutputsTest, TwoNewOutputsOfOnePathAreRefused) {
  const test::TempPath trace("new.csv");
  const std::filesystem::path p(trace.str());
  const std::string other = (p.parent_path() / "." / p.filename()).string();
  const std::string s = Q(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml");
  const test::Process r =
      test::RunHeadless("run " + s + " --trace " + Q(trace.str()) + " --json " + Q(other), true, 20);
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.out.find("--trace and --json name the same file"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(trace.str()));
}

// --force lets an output replace a results file (asked for), and /dev/null may take two outputs.
TEST(CliOutputsTest, ForceReplacesAResultsFileAndDevicesAreNotFiles) {
  const test::TempPath results("forced.csv");
  test::WriteFile(results.str(), TwoTrials());
  const std::string s = Q(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml");
  const test::Process p = test::RunHeadless("run " + s + " --quiet --json " + Q(results.str()) + " --force", true, 60);
  EXPECT_EQ(p.exit_code, 0) << p.out;
  EXPECT_EQ(test::ReadFile(results.str()).rfind("{", 0), 0u);
  const test::Process d = test::RunHeadless("run " + s + " --quiet --json /dev/null --trace /dev/null", true, 60);
  EXPECT_EQ(d.exit_code, 0) << d.out;
}

// The trial's row is written before the summary: a summary that cannot be written loses no trial.
TEST(CliOutputsTest, AFailingSummaryKeepsTheTrialsRow) {
  const test::TempPath results("kept.csv");
  const std::string s = Q(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml");
  const test::Process p =
      test::RunHeadless("run " + s + " --quiet --json /dev/full --results " + Q(results.str()), true, 60);
  EXPECT_EQ(p.exit_code, 1) << p.out;
  ResultsFile rf;
  ASSERT_FALSE(ReadResults(results.str(), &rf).has_value());
  EXPECT_EQ(rf.rows.size(), 1u);
}

// The GUI's flags that the issue found taken silently: each refused before a window opens (the headless
// binary runs the same checks, then says it has no GUI).
TEST(CliOutputsTest, GuiFlagsAreCheckedBeforeAWindowOpens) {
  const struct {
    const char* args;
    const char* says;
  } cases[] = {
      {"gui --frames 3", "--frames: counts the frames before --screenshot, which is not given (got --frames 3)"},
      {"gui --screenshot g.jpg", "--screenshot: expected a PNG file name ending in .png, got 'g.jpg'"},
      {"gui --screenshot g.png --frames 1.5", "--frames: expected a whole number of frames from 1 to 1000, got '1.5'"},
      {"gui --screenshot g.png --frames 100000",
       "--frames: expected a whole number of frames from 1 to 1000, got '100000'"},
      {"gui --size ''", "--size: expected WxH with 64 <= W <= 3840 and 64 <= H <= 2160, got ''"},
  };
  for (const auto& c : cases) {
    const test::Process p = test::RunHeadless(c.args, true, 20);
    EXPECT_EQ(p.exit_code, 2) << c.args << ": " << p.out;
    EXPECT_NE(p.out.find(c.says), std::string::npos) << c.args << ": " << p.out;
  }
}

// Flags that were taken silently, and messages that did not echo the value as typed.
TEST(CliOutputsTest, BadFlagsNameTheValueAsTyped) {
  const std::string s = Q(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml");
  const test::TempPath results("since.csv");
  test::WriteFile(results.str(), TwoTrials());
  const struct {
    std::string args;
    std::string says;
  } cases[] = {
      {"compare " + s + " --timeout nan", "--timeout: expected seconds in (0, 1e6], got 'nan'"},
      {"compare " + s + " --case ''", "--case: expected a case name, got ''"},
      {"check " + s + " --case ''", "--case: expected a case name, got ''"},
      {"map serial --lengths 0.2,0.15 --layer aspects --size 16 --out m.png --aspect -1",
       "--aspect: expected an aspect number >= 0, got '-1'"},
      {"map serial --lengths 0.2,0.15 --layer modes --size 16 --out m.png --mode ''",
       "--mode: expected a mode, got ''"},
      {"report " + Q(results.str()) + " --since 2026-02-30", "got '2026-02-30'"},
      {"report " + Q(results.str()) + " --since 2026-01-01T25:00:00Z", "got '2026-01-01T25:00:00Z'"},
      {"report " + Q(results.str()) + " --since 9999-99-99", "got '9999-99-99'"},
  };
  for (const auto& c : cases) {
    const test::Process p = test::RunHeadless(c.args, true, 20);
    EXPECT_EQ(p.exit_code, 2) << c.args << ": " << p.out;
    EXPECT_NE(p.out.find(c.says), std::string::npos) << c.args << ": " << p.out;
  }
}

}  // namespace
}  // namespace kinhaptics::cli
