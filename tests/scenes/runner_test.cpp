// Tests scenes/src/runner.cpp: the headless runner on the default study cases, its trace and summary.
#include "kinhaptics/scenes/runner.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <sstream>

#include "test_util.h"

namespace kinhaptics::scenes {
using evaluation::TrialResult;
namespace {

using engine::Behaviour;
using engine::MechanismKind;

// Golden trace: FNV-1a 64 of the trace CSV bytes of `kinhaptics run scenes/default.toml --mechanism fivebar
// --case smooth --behaviour dynamic --trace T.csv` (the compiled-in default scene). It changes only when
// the engine, the servo loop, the scripted hand, the scene or the trace format changes. To regenerate:
// run this test (ctest -R GoldenTrace --output-on-failure) and copy the hash it prints into kGoldenTraceHash;
// say in the commit why the trace changed.
constexpr std::uint64_t kGoldenTraceHash = 0x6e1407d362a606feull;

std::uint64_t Fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : bytes) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return h;
}

RunSummary RunOne(MechanismKind k, const std::string& name, Behaviour b, bool mode_change = true,
                  std::ostream* trace = nullptr) {
  static const Scene scene = DefaultScene();
  RunOptions o;
  o.case_name = name;
  o.mechanism = k;
  o.behaviour = b;
  o.apply_mode_change = mode_change;
  o.trace = trace;
  return RunCase(scene, o);
}

class RunnerBehaviourTest : public ::testing::TestWithParam<std::tuple<MechanismKind, Behaviour>> {};

TEST_P(RunnerBehaviourTest, ScriptedHandReachesTheSmoothCase) {
  const auto [k, b] = GetParam();
  const RunSummary s = RunOne(k, "smooth", b);
  EXPECT_TRUE(s.caught);
  EXPECT_TRUE(s.reached) << SummaryJson(s);
  EXPECT_EQ(s.stop_reason, "reached");
  EXPECT_EQ(s.singularity_crossings, 0);
  EXPECT_EQ(s.overruns, 0u);
  EXPECT_GT(s.time_s, 0.0);
  EXPECT_GT(s.path_length_m, 0.0);
}

TEST_P(RunnerBehaviourTest, ModeChangeCaseSucceedsAfterTheChange) {
  const auto [k, b] = GetParam();
  const RunSummary s = RunOne(k, "mode_change", b, true);
  EXPECT_TRUE(s.reached) << SummaryJson(s);
  EXPECT_EQ(s.mode_changes, 1);
  EXPECT_EQ(s.singularity_crossings, 0);
}

// Without the mode change the target cannot be reached in the initial mode: the kinematic linkage stops at
// the wall (a stop or a parallel singularity); the dynamic one can only get there by crossing a singularity
// into another mode (the counter sees it).
TEST_P(RunnerBehaviourTest, ModeChangeCaseFailsInTheInitialMode) {
  const auto [k, b] = GetParam();
  const RunSummary s = RunOne(k, "mode_change", b, false);
  EXPECT_EQ(s.mode_changes, 0);
  if (b == Behaviour::kKinematic) {
    EXPECT_FALSE(s.reached) << SummaryJson(s);
    // Held at the wall (E slides along it until the hand's push is square to it): the runner says so once
    // the hand has stalled for a second, well before the case's time-out.
    EXPECT_EQ(s.stop_reason, "blocked") << SummaryJson(s);
    double timeout = 0;
    for (const auto& c : DefaultScene().cases) {
      if (c.name == "mode_change" && c.mechanism == k) timeout = c.timeout;
    }
    EXPECT_LT(s.time_s, timeout - 5.0) << SummaryJson(s);
  } else {
    EXPECT_TRUE(!s.reached || s.singularity_crossings > 0) << SummaryJson(s);
  }
}

INSTANTIATE_TEST_SUITE_P(BothMechanismsBothBehaviours, RunnerBehaviourTest,
                         ::testing::Combine(::testing::Values(MechanismKind::kSerial, MechanismKind::kFiveBar),
                                            ::testing::Values(Behaviour::kKinematic, Behaviour::kDynamic)));

// Every case of every shipped scene can be done by the scripted hand in the scene's own behaviour.
TEST(RunnerTest, ScriptedHandCompletesEveryShippedCase) {
  for (const auto& f : test::ShippedScenes()) {
    SceneResult r = LoadScene(f);
    ASSERT_TRUE(std::holds_alternative<Scene>(r)) << std::get<ParseError>(r).ToString();
    const Scene& scene = std::get<Scene>(r);
    for (const auto& c : scene.cases) {
      RunOptions o;
      o.case_name = c.name;
      o.mechanism = c.mechanism;
      const RunSummary s = RunCase(scene, o);
      EXPECT_TRUE(s.reached) << f << ": " << SummaryJson(s);
    }
  }
}

TEST(RunnerTest, CloseCasePassesThroughTheFrictionZone) {
  for (MechanismKind k : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    const RunSummary s = RunOne(k, "close", Behaviour::kKinematic);
    EXPECT_TRUE(s.reached) << SummaryJson(s);
    EXPECT_LT(s.index_min, DefaultScene().Setup(k).params.friction.f1) << SummaryJson(s);
    EXPECT_GT(s.force_max_n, 0.0);
  }
}

TEST(RunnerTest, GoldenTraceOfADynamicFiveBarRunIsBitIdentical) {
  std::ostringstream trace;
  const RunSummary s = RunOne(MechanismKind::kFiveBar, "smooth", Behaviour::kDynamic, true, &trace);
  ASSERT_TRUE(s.reached);
  const std::uint64_t h = Fnv1a(trace.str());
  char hex[32];
  std::snprintf(hex, sizeof(hex), "0x%016llxull", static_cast<unsigned long long>(h));
  EXPECT_EQ(h, kGoldenTraceHash) << "trace hash is now " << hex << " (" << trace.str().size() << " bytes)";
}

TEST(RunnerTest, TwoRunsGiveTheSameTraceBytes) {
  std::ostringstream a, b;
  RunOne(MechanismKind::kSerial, "close", Behaviour::kDynamic, true, &a);
  RunOne(MechanismKind::kSerial, "close", Behaviour::kDynamic, true, &b);
  EXPECT_EQ(a.str(), b.str());
}

TEST(RunnerTest, TraceHasAHeaderAndOneRowPerTick) {
  std::ostringstream trace;
  const RunSummary s = RunOne(MechanismKind::kSerial, "smooth", Behaviour::kKinematic, true, &trace);
  const std::string t = trace.str();
  EXPECT_EQ(t.substr(0, t.find('\n')), TraceHeader());
  const auto lines = static_cast<std::uint64_t>(std::count(t.begin(), t.end(), '\n'));
  EXPECT_EQ(lines, s.ticks + 1);
  const std::string header = TraceHeader();
  const auto columns = std::count(header.begin(), header.end(), ',') + 1;
  const std::string last = t.substr(t.rfind('\n', t.size() - 2) + 1);
  EXPECT_EQ(std::count(last.begin(), last.end(), ',') + 1, columns);
}

TEST(RunnerTest, SummaryJsonHasEveryDocumentedKey) {
  const RunSummary s = RunOne(MechanismKind::kFiveBar, "smooth", Behaviour::kKinematic);
  const auto j = nlohmann::json::parse(SummaryJson(s));
  for (const char* key : {"scene", "case", "mechanism", "device", "behaviour", "reached", "time_s", "index_min",
                          "index_max", "path_length_m", "force_max_n", "singularity_crossings", "mode_changes",
                          "loop_gap_max_m", "ticks", "overruns"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["mechanism"], "fivebar");
  EXPECT_EQ(j["reached"], true);
}

TEST(RunnerTest, ForceFeedbackOffSendsNoForce) {
  RunOptions o;
  o.case_name = "close";
  o.mechanism = MechanismKind::kSerial;
  o.force_feedback = false;
  const RunSummary s = RunCase(DefaultScene(), o);
  EXPECT_EQ(s.force_max_n, 0.0);
  EXPECT_LT(s.index_min, 0.5);  // the cues are still computed
}

// The line appears once the run has taken progress_after of wall time (1 s by default; 0 here, so that the
// test does not depend on the machine's speed), and ends with a newline.
TEST(RunnerTest, ProgressLineForLongRuns) {
  std::ostringstream progress;
  RunOptions o;
  o.case_name = "smooth";
  o.mechanism = MechanismKind::kSerial;
  o.progress = &progress;
  o.progress_after = 0.0;
  RunCase(DefaultScene(), o);
  const std::string p = progress.str();
  EXPECT_EQ(p.rfind("\rkinhaptics run: serial/smooth ", 0), 0u) << p;
  EXPECT_EQ(p.back(), '\n');
  std::ostringstream none;
  o.progress = &none;
  o.progress_after = 1e9;
  RunCase(DefaultScene(), o);
  EXPECT_EQ(none.str(), "");
}

TEST(RunnerTest, TimeoutStopsTheRun) {
  RunOptions o;
  o.case_name = "close";
  o.mechanism = MechanismKind::kFiveBar;
  o.timeout = 0.5;
  const RunSummary s = RunCase(DefaultScene(), o);
  EXPECT_FALSE(s.reached);
  EXPECT_EQ(s.stop_reason, "timeout");
  EXPECT_EQ(s.ticks, 500u);
}

// A very slow hand (0.5 mm/s) is slow, not blocked: the stall test scales with the case's speed.
TEST(RunnerTest, ASlowHandIsNotTakenForABlockedOne) {
  Scene scene = DefaultScene();
  for (auto& c : scene.cases) c.speed = 5e-4;
  RunOptions o;
  o.case_name = "smooth";
  o.mechanism = MechanismKind::kSerial;
  o.timeout = 3.0;
  const RunSummary s = RunCase(scene, o);
  EXPECT_EQ(s.stop_reason, "timeout") << SummaryJson(s);
  EXPECT_GT(s.path_length_m, 1e-3) << SummaryJson(s);  // it was moving all along
}

TEST(RunnerTest, UnknownCaseOrDeviceThrowsNamingTheFlag) {
  RunOptions o;
  o.case_name = "nope";
  try {
    RunCase(DefaultScene(), o);
    ADD_FAILURE() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--case: no case named 'nope'", 0), 0u) << e.what();
  }
  o.case_name.clear();
  o.device = "stylus";
  EXPECT_THROW(RunCase(DefaultScene(), o), std::invalid_argument);
  for (const char* d : {"haply", "joystick"}) {
    o.device = d;
    try {
      RunCase(DefaultScene(), o);
      ADD_FAILURE() << "no throw for " << d;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("--device: only \"scripted\" runs headless", 0), 0u) << what;
      EXPECT_NE(what.find(d == std::string("haply") ? "the haply need the GUI" : "mouse, scripted, stylus, haply"),
                std::string::npos)
          << what;
      EXPECT_NE(what.find(std::string("got \"") + d + "\""), std::string::npos) << what;
    }
  }
}

TEST(RunnerTest, DefaultCaseHeadlessPrintsOneJsonLine) {
  std::ostringstream out;
  EXPECT_EQ(RunDefaultCaseHeadless(out), 0);
  const std::string text = out.str();
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
  EXPECT_EQ(nlohmann::json::parse(text)["case"], DefaultScene().cases.front().name);
}

TEST(RunnerTest, TrialResultCarriesTheSummary) {
  const RunSummary s = RunOne(MechanismKind::kSerial, "smooth", Behaviour::kKinematic);
  const TrialResult r = ToTrialResult(s, "p01", true);
  EXPECT_EQ(r.participant, "p01");
  EXPECT_EQ(r.case_name, "smooth");
  EXPECT_EQ(r.device, "scripted");
  EXPECT_EQ(r.time_s, s.time_s);
  EXPECT_EQ(r.reached, s.reached);
  EXPECT_EQ(r.timestamp.size(), 20u);
}

}  // namespace
}  // namespace kinhaptics::scenes
