// Tests that a stop is a wall the hand can lean on, through the servo loop with the scripted hand and its
// Touch envelope (0.88 N continuous, 3.3 N peak): the constraint is served before the friction, so that a
// hand leaning on a joint stop of either mechanism, or on an obstacle's rim, in either behaviour, is pushed
// back with at least 85 % of the continuous force for as long as it leans once the peak is spent; and the
// direction-safe fall limit: over every shipped case in both behaviours and these leans, no tick reduces the
// force sent along its previous direction by more than 0.1 N, nothing above the peak, nothing non-finite,
// and where the limit holds the hand's force apart from the model's, the difference is bounded in size and
// in time.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include "kinhaptics/haptics/force_envelope.h"
#include "kinhaptics/haptics/mouse_device.h"
#include "kinhaptics/haptics/scripted_hand.h"
#include "kinhaptics/haptics/servo_loop.h"
#include "kinhaptics/mechanisms/five_bar.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/scenes/runner.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

using engine::Behaviour;
using engine::MechanismKind;

// The wall's share of the continuous force a leaning hand gets [-] (the bar).
constexpr double kWallShare = 0.85;
// A lean: the proxy this far past E [m].
constexpr double kLeanDepth = 0.02;
// The first part of a lean that may still spend the peak and fall from it [s].
constexpr double kImpact = 0.5;
// How long each lean is held and checked [s].
constexpr double kLeanTime = 2.0;
// The fall limit per 1 ms tick [N], and rounding.
const double kFall = haptics::ForceEnvelope{}.fall_rate * 1e-3;
constexpr double kRound = 1e-9;

struct Lean {
  std::string name;
  engine::SimulationParams params;
  Eigen::Vector2d from = Eigen::Vector2d::Zero();  // E's start [m]
  Eigen::Vector2d to = Eigen::Vector2d::Zero();    // where the hand leans [m]
};

// The serial arm of the default scene, joint 1's stop at -90 deg: from theta = (-1.2, 0) the hand leans
// on (-0.2, -0.2) m, which no posture reaches within the stops (E's x >= -l2 = -0.15 m there): on the stop
// E is at best (-0.15, -0.2), 50 mm away.
Lean SerialStop() {
  Lean l;
  l.name = "serial joint-1 stop";
  l.params = DefaultScene().serial.params;
  const auto& arm = std::get<mechanisms::SerialArm>(l.params.linkage);
  EXPECT_TRUE(arm.limits[0].enabled);
  l.from = mechanisms::EndEffectorPosition(arm, {-1.2, 0.3});
  l.to = Eigen::Vector2d(-0.2, -0.2);
  return l;
}

// The default five-bar with a stop on theta1 0.25 rad below its start pose; the hand leans toward the pose
// 0.7 rad below the start (theta2 kept).
Lean FiveBarStop() {
  Lean l;
  l.name = "five-bar theta1 stop";
  l.params = DefaultScene().fivebar.params;
  l.params.behaviour = Behaviour::kKinematic;
  engine::Simulation start(l.params);
  const engine::StepOutput& s0 = start.state();
  auto& fb = std::get<mechanisms::FiveBar>(l.params.linkage);
  fb.limits[0] = {true, s0.q[0] - 0.25, s0.q[0] + 1.5};
  l.from = s0.p_WE;
  const auto c = mechanisms::SolveDirect(fb, {s0.q[0] - 0.7, s0.q[1]}, s0.mode.assembly);
  EXPECT_TRUE(c.has_value());
  if (c) l.to = mechanisms::EndEffectorPosition(fb, *c);
  return l;
}

// The serial arm with a 40 mm disc 50 mm ahead of E; the hand leans on its centre (wherever E is held on
// the rim, the proxy is about 40 mm past it).
Lean ObstacleRim() {
  Lean l;
  l.name = "serial obstacle rim";
  l.params = DefaultScene().serial.params;
  const auto& arm = std::get<mechanisms::SerialArm>(l.params.linkage);
  l.from = mechanisms::EndEffectorPosition(arm, {0.3, 1.4});
  const Eigen::Vector2d dir(0.0, 1.0);
  l.params.obstacles.count = 1;
  l.params.obstacles.discs[0] = {l.from + 0.09 * dir, 0.04};
  l.to = l.from + 0.09 * dir;
  return l;
}

std::vector<Lean> Leans() { return {SerialStop(), FiveBarStop(), ObstacleRim()}; }

// Runs a lean with the default scripted hand (200 N/m, 8 N*s/m, 20 mm lead) walking at 0.2 m/s to l.to and
// holding there until kImpact + kLeanTime after the lean began (or 10 s): the hand's walk is over and the
// proxy is more than kLeanDepth past E. on_tick gets each snapshot and the lean's start (-1 before).
void RunLean(const Lean& l, Behaviour b, const std::function<void(const haptics::Snapshot&, double)>& on_tick) {
  haptics::ServoLoopConfig cfg;
  cfg.sim = l.params;
  cfg.sim.behaviour = b;
  cfg.start_device = haptics::DeviceKind::kScripted;
  cfg.period = cfg.sim.dt;
  cfg.scripted_mapping = haptics::WorkspaceMapping{};
  haptics::ScriptedHandParams hp;
  hp.speed = 0.2;
  hp.dt = cfg.sim.dt;
  haptics::MouseDevice mouse;
  haptics::ScriptedHand hand(hp);
  haptics::ServoLoop loop(cfg, {&mouse, &hand, nullptr});
  ASSERT_TRUE(loop.simulation().Reset(l.from, cfg.start_mode)) << l.name;
  hand.SetPath({Eigen::Vector3d(l.from.x(), l.from.y(), 0.0), Eigen::Vector3d(l.to.x(), l.to.y(), 0.0)});
  double lean_start = -1;
  for (int i = 0; i < 10000; ++i) {
    loop.Tick();
    const haptics::Snapshot& s = loop.last();
    const bool walked = hand.progress() >= (l.to - l.from).norm() - 1e-9;
    if (lean_start < 0 && walked && (s.p_WProxy - s.step.p_WE).norm() > kLeanDepth) lean_start = s.step.time;
    on_tick(s, lean_start);
    if (lean_start >= 0 && s.step.time > lean_start + kImpact + kLeanTime + 0.01) break;
  }
}

class LeanTest : public ::testing::TestWithParam<Behaviour> {};

// After the impact the wall part of the force sent, its component along E -> proxy with the opposite sign,
// is >= 85 % of the continuous force on every tick of the 2 s lean, the proxy staying more than 20 mm past E.
TEST_P(LeanTest, TheHandLeaningOnAStopIsPushedBackWithMostOfTheContinuousForce) {
  const Behaviour b = GetParam();
  const double cont = haptics::ScriptedHandParams{}.max_continuous_force;
  for (const Lean& l : Leans()) {
    const std::string what = l.name + " (" + std::string(engine::ToString(b)) + ")";
    double lean_start = -1, wall_min = 1e9, depth_min = 1e9, last_time = 0;
    long checked = 0, squeezed = 0;
    RunLean(l, b, [&](const haptics::Snapshot& s, double start) {
      const Eigen::Vector2d d = s.p_WProxy - s.step.p_WE;
      lean_start = start;
      last_time = s.step.time;
      if (lean_start < 0 || s.step.time < lean_start + kImpact || s.step.time > lean_start + kImpact + kLeanTime)
        return;
      ++checked;
      depth_min = std::min(depth_min, d.norm());
      const double wall = -s.f_D_sent.head<2>().dot(d.normalized());
      wall_min = std::min(wall_min, wall);
      squeezed += s.step.friction_squeezed ? 1 : 0;
    });
    ASSERT_GE(lean_start, 0.0) << what << ": the proxy never went 20 mm past E once the hand had walked";
    EXPECT_GE(checked, static_cast<long>(0.99 * kLeanTime * 1000)) << what << ": the lean ended at " << last_time;
    EXPECT_GT(depth_min, kLeanDepth) << what << ": the hand stopped leaning";
    EXPECT_GE(wall_min, kWallShare * cont) << what;
    RecordProperty(what + " wall_min_n", std::to_string(wall_min));
    RecordProperty(what + " depth_min_m", std::to_string(depth_min));
  }
}

INSTANTIATE_TEST_SUITE_P(Behaviours, LeanTest, ::testing::Values(Behaviour::kKinematic, Behaviour::kDynamic),
                         [](const auto& param_info) { return std::string(engine::ToString(param_info.param)); });

// The sent force's rate rule, per run: the largest fall along the previous direction in one tick, the
// largest |f_sent|, non-finite values, and the fade (the part of f_sent the rule added over what the model
// gave the hand): its largest size and longest stretch of consecutive ticks.
struct RateCheck {
  Eigen::Vector3d prev = Eigen::Vector3d::Zero();
  double worst_fall = 0, sent_max = 0, fade_max = 0;
  long nonfinite = 0, run = 0, longest = 0, ticks = 0;
  void Add(const haptics::Snapshot& s) {
    const Eigen::Vector3d& f = s.f_D_sent;
    ++ticks;
    if (!f.allFinite() || !s.f_D_fade.allFinite()) {
      ++nonfinite;
      return;
    }
    if (const double m = prev.norm(); m > 0.0) worst_fall = std::max(worst_fall, m - f.dot(prev / m));
    sent_max = std::max(sent_max, f.norm());
    const double fade = s.f_D_fade.norm();
    fade_max = std::max(fade_max, fade);
    run = fade > 0.0 ? run + 1 : 0;
    longest = std::max(longest, run);
    prev = f;
  }
};

void ExpectRateRule(const RateCheck& r, const std::string& what) {
  const haptics::ForceEnvelope touch = haptics::TouchEnvelope();
  EXPECT_GT(r.ticks, 100) << what;
  EXPECT_EQ(r.nonfinite, 0) << what;
  EXPECT_LE(r.worst_fall, kFall + kRound) << what;
  EXPECT_LE(r.sent_max, touch.peak_force + kRound) << what;
  // The documented bound: a fade is at most |f_prev| + |f_new| <= 2 x peak in size and lasts at most
  // peak / (fall_rate dt) + 1 ticks (33 + 1 from the Touch's peak).
  EXPECT_LE(r.fade_max, 2.0 * touch.peak_force + kRound) << what;
  EXPECT_LE(r.longest, static_cast<long>(std::ceil(touch.peak_force / kFall)) + 1) << what;
}

TEST(RateRuleTest, NoTickTakesMoreThanATenthOfANewtonOffTheForceAlongItsDirection) {
  long runs = 0, longest = 0;
  double fade_max = 0;
  for (const Behaviour b : {Behaviour::kKinematic, Behaviour::kDynamic}) {
    for (const std::string& file : test::ShippedScenes()) {
      SceneResult loaded = LoadScene(file);
      ASSERT_TRUE(std::holds_alternative<Scene>(loaded)) << file;
      const Scene& scene = std::get<Scene>(loaded);
      for (const StudyCase& c : scene.cases) {
        RunOptions o;
        o.case_name = c.name;
        o.mechanism = c.mechanism;
        o.behaviour = b;
        RateCheck r;
        o.on_tick = [&](const haptics::Snapshot& s) { r.Add(s); };
        const RunSummary sum = RunCase(scene, o);
        ExpectRateRule(r, file + " " + c.name + " (" + std::string(engine::ToString(b)) + "): " + SummaryJson(sum));
        longest = std::max(longest, r.longest);
        fade_max = std::max(fade_max, r.fade_max);
        ++runs;
      }
    }
    for (const Lean& l : Leans()) {
      RateCheck r;
      RunLean(l, b, [&](const haptics::Snapshot& s, double) { r.Add(s); });
      ExpectRateRule(r, l.name + " (" + std::string(engine::ToString(b)) + ")");
      longest = std::max(longest, r.longest);
      fade_max = std::max(fade_max, r.fade_max);
      ++runs;
    }
  }
  EXPECT_GE(runs, 20);
  RecordProperty("fade_longest_ticks", std::to_string(longest));
  RecordProperty("fade_max_n", std::to_string(fade_max));
  std::printf("fade: longest %ld ticks, largest %.3f N over %ld runs\n", longest, fade_max, runs);
}

// Kinematic stops without a whip: a hand sweeping fast past a stop, the proxy far beyond it and passing near
// the stop circle's centre, never makes E slide faster than the proxy drives it (plus the 0.05 m/s settling).
TEST(KinematicStopTest, ESlidesAlongAStopNoFasterThanTheProxyDrivesIt) {
  Lean l = SerialStop();
  const auto& arm = std::get<mechanisms::SerialArm>(l.params.linkage);
  const double stop = arm.limits[0].min;
  // Deep past the stop, then across: the proxy's projection onto the stop circle races round it.
  const Eigen::Vector2d deep = mechanisms::EndEffectorPosition(arm, {stop - 0.9, 0.3});
  const Eigen::Vector2d across = mechanisms::EndEffectorPosition(arm, {stop - 0.9, 2.6});
  haptics::ServoLoopConfig cfg;
  cfg.sim = l.params;
  cfg.sim.behaviour = Behaviour::kKinematic;
  cfg.start_device = haptics::DeviceKind::kScripted;
  cfg.scripted_mapping = haptics::WorkspaceMapping{};
  haptics::ScriptedHandParams hp;
  hp.speed = 3.0;
  hp.stiffness = 2000;
  hp.max_lead = 0.01;
  haptics::MouseDevice mouse;
  haptics::ScriptedHand hand(hp);
  haptics::ServoLoop loop(cfg, {&mouse, &hand, nullptr});
  ASSERT_TRUE(loop.simulation().Reset(l.from, cfg.start_mode));
  hand.SetPath({Eigen::Vector3d(l.from.x(), l.from.y(), 0), Eigen::Vector3d(deep.x(), deep.y(), 0),
                Eigen::Vector3d(across.x(), across.y(), 0), Eigen::Vector3d(deep.x(), deep.y(), 0)},
               {0.5, 3.0, 3.0});
  Eigen::Vector2d e_prev = loop.simulation().state().p_WE, proxy_prev = e_prev;
  double worst = 0, slide_max = 0, proxy_max = 0;
  long clamped = 0;
  for (int i = 0; i < 4000; ++i) {
    loop.Tick();
    const haptics::Snapshot& s = loop.last();
    const double e_move = (s.step.p_WE - e_prev).norm(), proxy_move = (s.p_WProxy - proxy_prev).norm();
    if (i > 0 && s.step.clamped) {
      ++clamped;
      worst = std::max(worst, e_move - proxy_move - 0.05 * 1e-3);
      slide_max = std::max(slide_max, e_move / 1e-3);
      proxy_max = std::max(proxy_max, proxy_move / 1e-3);
    }
    e_prev = s.step.p_WE;
    proxy_prev = s.p_WProxy;
  }
  EXPECT_GT(clamped, 500);
  EXPECT_GT(proxy_max, 1.0) << "the proxy never swept fast past the stop: the sweep tests nothing";
  RecordProperty("e_slide_max_m_per_s", std::to_string(slide_max));
  EXPECT_LE(worst, 1e-9) << "E slid " << worst << " m farther than the proxy in one step";
}

}  // namespace
}  // namespace kinhaptics::scenes
