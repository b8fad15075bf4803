// Tests the runner's obstacles (scenes/src/runner.cpp with engine/ obstacles): a scripted hand pulled straight
// through every obstacle of every shipped scene never puts E inside it (kinematic) or more than
// kObstacleTolerance in (dynamic), the summary and the results row count the contacts and the depth, and a
// trial whose E entered an obstacle (the physics defeated by the test hook) is not reached.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <variant>
#include <vector>

#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/scenes/runner.h"
#include "kinhaptics/scenes/scene.h"

namespace kinhaptics::scenes {
using evaluation::FormatResultRow;
using evaluation::kObstacleTolerance;
using evaluation::ParseResults;
using evaluation::ResultsFile;
using evaluation::ResultsHeader;
using evaluation::TrialResult;
namespace {

using engine::Behaviour;

std::vector<Scene> ShippedScenes() {
  std::vector<Scene> out;
  for (const auto& e : std::filesystem::directory_iterator(KINHAPTICS_SCENES_SOURCE_DIR)) {
    if (e.path().extension() != ".toml") continue;
    SceneResult r = LoadScene(e.path().string());
    EXPECT_TRUE(std::holds_alternative<Scene>(r)) << e.path();
    if (auto* s = std::get_if<Scene>(&r)) out.push_back(std::move(*s));
  }
  return out;
}

// A scene with one case: `base` walked straight from its origin to `target`, no waypoints, no mode change.
Scene StraightCase(const Scene& scene, const StudyCase& base, const Eigen::Vector2d& target) {
  Scene s = scene;
  StudyCase c = base;
  c.name = base.name + "_straight";
  c.waypoints.clear();
  c.mode_change.reset();
  c.p_WTarget = target;
  c.timeout = 8.0;
  s.cases = {c};
  return s;
}

TEST(RunnerObstaclesTest, StraightPullThroughEveryShippedObstacleNeverPutsEInside) {
  int pulls = 0;
  for (const Scene& scene : ShippedScenes()) {
    for (const StudyCase& c : scene.cases) {
      for (const Obstacle& ob : c.obstacles) {
        // From the origin through the centre to 2 cm past the far rim.
        const Eigen::Vector2d u = (ob.p_WC - c.p_WOrigin).normalized();
        const Eigen::Vector2d beyond = ob.p_WC + (ob.radius + 0.02) * u;
        const Scene s = StraightCase(scene, c, beyond);
        for (Behaviour b : {Behaviour::kKinematic, Behaviour::kDynamic}) {
          RunOptions o;
          o.behaviour = b;
          const RunSummary r = RunCase(s, o);
          const std::string what =
              scene.path + " " + c.name + " " + std::string(engine::ToString(b)) + " " + SummaryJson(r);
          ASSERT_TRUE(r.caught) << what;
          EXPECT_NE(r.stop_reason, "entered obstacle") << what;
          if (b == Behaviour::kKinematic) {
            EXPECT_LE(r.obstacle_penetration_max_m, 0.0) << what;
          } else {
            EXPECT_LE(r.obstacle_penetration_max_m, kObstacleTolerance) << what;
          }
          EXPECT_GE(r.obstacle_contacts, 1) << what;
          ++pulls;
        }
      }
    }
  }
  EXPECT_GE(pulls, 2 * 5) << "the shipped scenes hold five obstacles";
}

// Pulled past every shipped obstacle off its centre (aimed at a point half a radius beside the far rim), E is
// held outside it (kinematic: at all; dynamic: within the tolerance). Whether E then gets round depends on
// the lesson: these obstacles leave only a narrow way near a singularity (the engine's tests show the slide).
TEST(RunnerObstaclesTest, OffCentrePullPastEveryShippedObstacleNeverPutsEInside) {
  int pulls = 0;
  for (const Scene& scene : ShippedScenes()) {
    for (const StudyCase& c : scene.cases) {
      for (const Obstacle& ob : c.obstacles) {
        const Eigen::Vector2d u = (ob.p_WC - c.p_WOrigin).normalized(), n(-u.y(), u.x());
        const Eigen::Vector2d aim = ob.p_WC + (ob.radius + 0.03) * u + 0.5 * ob.radius * n;
        const Scene s = StraightCase(scene, c, aim);
        for (Behaviour b : {Behaviour::kKinematic, Behaviour::kDynamic}) {
          RunOptions o;
          o.behaviour = b;
          const RunSummary r = RunCase(s, o);
          const std::string what =
              scene.path + " " + c.name + " " + std::string(engine::ToString(b)) + " " + SummaryJson(r);
          EXPECT_GE(r.obstacle_contacts, 1) << what;
          EXPECT_LE(r.obstacle_penetration_max_m, b == Behaviour::kKinematic ? 0.0 : kObstacleTolerance) << what;
          ++pulls;
        }
      }
    }
  }
  EXPECT_GE(pulls, 2 * 5);
}

// The report: the five-bar `close` case dragged straight from its origin to its target. Now E is
// stopped at the obstacle's rim (and may be dragged round it, never through).
TEST(RunnerObstaclesTest, FiveBarCloseCaseDraggedStraightDoesNotGoThrough) {
  const Scene scene = DefaultScene();
  const StudyCase* c = scene.FindCase("close", engine::MechanismKind::kFiveBar);
  ASSERT_NE(c, nullptr);
  const Scene s = StraightCase(scene, *c, c->p_WTarget);
  for (Behaviour b : {Behaviour::kKinematic, Behaviour::kDynamic}) {
    RunOptions o;
    o.behaviour = b;
    const RunSummary r = RunCase(s, o);
    EXPECT_GE(r.obstacle_contacts, 1) << SummaryJson(r);
    EXPECT_LE(r.obstacle_penetration_max_m, kObstacleTolerance) << SummaryJson(r);
    const auto j = nlohmann::json::parse(SummaryJson(r));
    EXPECT_EQ(j.at("obstacle_contacts").get<int>(), r.obstacle_contacts);
    EXPECT_DOUBLE_EQ(j.at("obstacle_penetration_max_m").get<double>(), r.obstacle_penetration_max_m);
    const TrialResult t = ToTrialResult(r, "p01", true);
    EXPECT_EQ(t.obstacle_contacts, r.obstacle_contacts);
    EXPECT_EQ(t.obstacle_penetration_max_m, r.obstacle_penetration_max_m);
  }
}

// The test hook leaves the discs out of the simulation: E goes straight through, and the penetration check
// alone makes the trial not reached.
TEST(RunnerObstaclesTest, TrialIsNotReachedWhenEEntersAnObstacle) {
  const Scene scene = DefaultScene();
  const StudyCase* c = scene.FindCase("close", engine::MechanismKind::kFiveBar);
  ASSERT_NE(c, nullptr);
  const Scene s = StraightCase(scene, *c, c->p_WTarget);
  for (Behaviour b : {Behaviour::kKinematic, Behaviour::kDynamic}) {
    RunOptions o;
    o.behaviour = b;
    o.obstacles_physical = false;
    const RunSummary r = RunCase(s, o);
    EXPECT_FALSE(r.reached) << SummaryJson(r);
    EXPECT_EQ(r.stop_reason, "entered obstacle") << SummaryJson(r);
    EXPECT_GT(r.obstacle_penetration_max_m, kObstacleTolerance) << SummaryJson(r);
  }
}

TEST(RunnerObstaclesTest, SceneReadsCollideLinksAndCapsTheObstacles) {
  const std::string head = "[[case]]\nname = \"c\"\nmechanism = \"serial\"\norigin = [0.25, 0]\ntarget = [0.2, 0.1]\n";
  SceneResult r =
      ParseScene(head + "collide_links = true\nobstacles = [{ center = [0.0, 0.3], radius = 0.01 }]\n", "t");
  ASSERT_TRUE(std::holds_alternative<Scene>(r)) << std::get<ParseError>(r).ToString();
  const StudyCase& c = std::get<Scene>(r).cases[0];
  EXPECT_TRUE(c.collide_links);
  const engine::ObstacleSet o = CaseObstacles(c);
  EXPECT_EQ(o.count, 1);
  EXPECT_TRUE(o.collide_links);
  EXPECT_EQ(o.discs[0].p_WC, Eigen::Vector2d(0.0, 0.3));
  std::string many = "obstacles = [";
  for (int i = 0; i < 9; ++i) many += std::string(i ? ", " : "") + "{ center = [0.0, 0.3], radius = 0.01 }";
  r = ParseScene(head + many + "]\n", "t");
  ASSERT_TRUE(std::holds_alternative<ParseError>(r));
  EXPECT_NE(std::get<ParseError>(r).ToString().find("at most 8 obstacles"), std::string::npos)
      << std::get<ParseError>(r).ToString();
  r = ParseScene(head + "collide_links = 1\n", "t");
  ASSERT_TRUE(std::holds_alternative<ParseError>(r));
  EXPECT_NE(std::get<ParseError>(r).ToString().find("collide_links"), std::string::npos);
}

TEST(RunnerObstaclesTest, ResultsRowRoundTripsTheObstacleColumns) {
  TrialResult t;
  t.timestamp = "2026-12-15T19:00:00Z";
  t.device = "scripted";  // the reader drops a row whose device, mechanism or behaviour is none of the kinds
  t.mechanism = "fivebar";
  t.behaviour = "dynamic";
  t.obstacle_contacts = 3;
  t.obstacle_penetration_max_m = 0.00042;
  ResultsFile f;
  ASSERT_FALSE(ParseResults(ResultsHeader() + "\n" + FormatResultRow(t) + "\n", "mem", &f));
  ASSERT_EQ(f.rows.size(), 1u);
  EXPECT_EQ(f.rows[0].obstacle_contacts, 3);
  EXPECT_EQ(f.rows[0].obstacle_penetration_max_m, 0.00042);
}

}  // namespace
}  // namespace kinhaptics::scenes
