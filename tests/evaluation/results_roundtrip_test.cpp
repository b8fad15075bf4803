// A property over random scenes: every row the runner appends is read back and counted by the report, for
// any parameters the scene loader accepts (stiff couplers, light or stiff hands, fine or coarse steps, both
// behaviours). The loader refuses what the hand cannot step stably; what it accepts always reads back.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <variant>

#include "kinhaptics/evaluation/report.h"
#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/scenes/runner.h"
#include "kinhaptics/scenes/scene.h"
#include "test_util.h"

namespace kinhaptics::evaluation {
using scenes::ParseError;
using scenes::ParseScene;
using scenes::RunCase;
using scenes::RunOptions;
using scenes::RunSummary;
using scenes::Scene;
using scenes::SceneResult;
using scenes::SummaryJson;
using scenes::ToTrialResult;
namespace {

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

TEST(ResultsRoundTripTest, EveryRowTheRunnerAppendsIsCountedByTheReport) {
  const std::string base = test::ReadFile(std::string(KINHAPTICS_SCENES_SOURCE_DIR) + "/default.toml");
  std::mt19937 rng(20261224);
  const auto log_uniform = [&](double lo, double hi) {
    return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
  };
  const test::TempPath results("roundtrip.csv");
  int appended = 0, refused = 0;
  for (int trial = 0; trial < 40; ++trial) {
    std::string text = base;
    // Most draws within what a hand can be, one in four far past it (which the loader must refuse).
    const bool wild = trial % 4 == 3;
    const double dt = log_uniform(2e-4, 2e-3);
    const double k_coupler = wild ? log_uniform(1e6, 1e9) : log_uniform(10, 1e4);
    std::string sim = "dt = " + Number(dt) + "\ncoupler = { stiffness = " + Number(k_coupler) +
                      ", damping = " + Number(log_uniform(0.01, 100)) + " }\n";
    // The [simulation] table's own dt and coupler lines give way to these.
    for (const char* key : {"\ndt = ", "\ncoupler = "}) {
      const std::size_t at = text.find(key);
      text.erase(at + 1, text.find('\n', at + 1) - at);
    }
    text.insert(text.find("[simulation]\n") + 13, sim);
    const std::string hand = "hand = { mass = " + Number(wild ? log_uniform(1e-9, 1e-3) : log_uniform(0.05, 10)) +
                             ", stiffness = " + Number(wild ? log_uniform(1e6, 1e12) : log_uniform(1, 3000)) +
                             ", damping = " + Number(log_uniform(0.01, 50)) + " }\n";
    text.insert(text.find("[[case]]\n") + 9, hand);
    SceneResult loaded = ParseScene(text, "random.toml");
    if (const auto* e = std::get_if<ParseError>(&loaded)) {
      ++refused;
      if (wild) {
        EXPECT_NE(e->ToString().find("cannot be stepped stably"), std::string::npos) << e->ToString();
      }
      continue;
    }
    const Scene scene = std::get<Scene>(std::move(loaded));
    RunOptions o;
    o.timeout = 1.0;
    o.behaviour = trial % 2 == 0 ? engine::Behaviour::kKinematic : engine::Behaviour::kDynamic;
    RunSummary s;
    try {
      s = RunCase(scene, o);
    } catch (const std::invalid_argument& e) {
      // The dynamic switch refuses a coupler too stiff for the links (its own reason); not a trial.
      ++refused;
      continue;
    }
    ASSERT_FALSE(AppendResult(results.str(), ToTrialResult(s, "p" + std::to_string(trial), true)).has_value());
    ++appended;
    ResultsFile rf;
    ASSERT_FALSE(ReadResults(results.str(), &rf).has_value());
    ASSERT_EQ(static_cast<int>(rf.rows.size()), appended)
        << "the row of trial " << trial << " was dropped: " << (rf.problems.empty() ? "" : rf.problems.back()) << "\n"
        << SummaryJson(s);
    EXPECT_EQ(rf.skipped, 0);
    EXPECT_TRUE(rf.notes.empty()) << rf.notes.front() << "\n" << SummaryJson(s);
    int counted = 0;
    for (const ReportGroup& g : ComputeReport(rf.rows).groups) counted += g.trials;
    EXPECT_EQ(counted, appended);
  }
  EXPECT_GE(appended, 20) << refused << " refused";
  EXPECT_GE(refused, 1) << "the random scenes should reach past what the hand can step";
}

}  // namespace
}  // namespace kinhaptics::evaluation
