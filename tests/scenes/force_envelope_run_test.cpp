// Tests the force envelope end to end (haptics/force_envelope.h through the runner's servo loop and the
// scripted hand with its Touch envelope): the linkage feels the coupler force the hand feels, a hand that
// pushes through a stop leaves the linkage on it, no step adds kinetic energy the force did not put in,
// the friction law is fitted into the envelope and rendered unclipped on every shipped case.
#include <gtest/gtest.h>

#include <cmath>
#include <variant>

#include "kinhaptics/haptics/force_envelope.h"
#include "kinhaptics/haptics/servo_loop.h"
#include "kinhaptics/mechanisms/serial_arm.h"
#include "kinhaptics/scenes/runner.h"
#include "test_util.h"

namespace kinhaptics::scenes {
namespace {

using engine::Behaviour;
using engine::MechanismKind;

// Newton's third law across the coupling is exact arithmetic up to rounding of O(1) N forces [N].
constexpr double kThirdLawTol = 1e-9;
// How far a joint may sit past its stop: one step's Baumgarte correction at the stop speed [rad].
constexpr double kStopTol = 1e-3;
// Kinetic energy may exceed the coupler's work by rounding only [J].
constexpr double kEnergyTol = 1e-9;
// "To 1 % of c", the fidelity bar [-].
constexpr double kFidelity = 0.01;

Scene Load(const std::string& path) {
  SceneResult r = LoadScene(path);
  if (auto* e = std::get_if<ParseError>(&r)) ADD_FAILURE() << e->ToString();
  return std::get<Scene>(r);
}

TEST(ForceEnvelopeRunTest, HandPushingThroughAStopLeavesTheDynamicArmOnIt) {
  const Scene scene = DefaultScene();
  const StudyCase* c = scene.FindCase("mode_change", MechanismKind::kSerial);
  ASSERT_NE(c, nullptr);
  const engine::SimulationParams& p = scene.serial.params;
  const haptics::ForceEnvelope touch = haptics::TouchEnvelope();
  RunOptions o;
  o.case_name = "mode_change";
  o.mechanism = MechanismKind::kSerial;
  o.behaviour = Behaviour::kDynamic;
  o.apply_mode_change = false;
  long ticks = 0, saturated = 0, on_stop = 0;
  double v_max = 0, ke_max = 0, ke_prev = 0, work_prev = 0, used_prev = 0, friction_prev = 0;
  long clipped_ticks = 0;
  Eigen::Vector2d q_prev = Eigen::Vector2d::Constant(std::nan(""));
  o.on_tick = [&](const haptics::Snapshot& s) {
    const engine::StepOutput& out = s.step;
    ++ticks;
    saturated += out.coupler_saturated ? 1 : 0;
    on_stop += out.at_limit ? 1 : 0;
    for (int i = 0; i < 2; ++i) {
      const auto& lim = std::get<kinhaptics::mechanisms::SerialArm>(p.linkage).limits[i];
      if (!lim.enabled) continue;
      EXPECT_GE(out.q[i], lim.min - kStopTol) << "t = " << out.time;
      EXPECT_LE(out.q[i], lim.max + kStopTol) << "t = " << out.time;
    }
    v_max = std::max(v_max, out.v_WE.norm());
    EXPECT_LE(out.v_WE.norm(), 1.0) << "t = " << out.time;
    // The coupler part of what the device got (the sent force less the friction overlay and less the fade
    // the direction-safe fall limit adds on the hand only, bounded by RateRuleTest) is the force on the
    // linkage, and its joint torques are what the linkage received.
    const Eigen::Vector2d coupler_sent = s.f_D_sent.head<2>() - out.f_friction_W - s.f_D_fade.head<2>();
    EXPECT_NEAR((coupler_sent - out.f_coupler_W).norm(), 0.0, kThirdLawTol) << "t = " << out.time;
    if (q_prev.allFinite()) {
      const Eigen::Vector2d tau =
          mechanisms::Jacobian(std::get<kinhaptics::mechanisms::SerialArm>(p.linkage), q_prev).transpose() *
          (-coupler_sent);
      EXPECT_NEAR((tau - out.joint_torque).norm(), 0.0, kThirdLawTol) << "t = " << out.time;
    }
    q_prev = out.q;
    EXPECT_LE(out.f_coupler_W.norm(), touch.peak_force + kThirdLawTol) << "t = " << out.time;
    EXPECT_LE(s.f_D_sent.norm(), touch.peak_force + kThirdLawTol) << "t = " << out.time;
    ke_max = std::max(ke_max, out.kinetic_energy);
    EXPECT_LE(out.kinetic_energy, out.coupler_work + kEnergyTol) << "t = " << out.time;
    // And step by step: no step adds more kinetic energy than the coupler's work in that step.
    if (ticks > 1 && out.coupler_work >= work_prev) {  // (a re-placement resets both to 0)
      EXPECT_LE(out.kinetic_energy - ke_prev, out.coupler_work - work_prev + kEnergyTol) << "t = " << out.time;
    }
    // When the envelope holds the force back, its limit takes at most 0.1 N per ms off what the two parts
    // used, |f_coupler| + |f_friction|: a ramp, never a step. (The sum of magnitudes, because the two parts
    // are limited together by magnitude; the model's own F(d) change is not the envelope's.)
    const double used = out.f_coupler_W.norm() + out.f_friction_W.norm();
    if (ticks > 1 && s.engaged && s.f_D_sent.norm() < s.f_D_command.norm() - 1e-9) {
      ++clipped_ticks;
      const double model_change = std::abs(out.friction_magnitude - friction_prev);
      EXPECT_GE(used, used_prev - touch.fall_rate * 1e-3 - model_change - 1e-9) << "t = " << out.time;
    }
    used_prev = used;
    friction_prev = out.friction_magnitude;
    ke_prev = out.kinetic_energy;
    work_prev = out.coupler_work;
  };
  const RunSummary sum = RunCase(scene, o);
  EXPECT_FALSE(sum.reached) << SummaryJson(sum);  // it needs the posture change it did not get
  EXPECT_GT(ticks, 1000);
  EXPECT_GT(saturated, 0) << "the hand never pushed the coupler to the envelope: the case tests nothing";
  EXPECT_GT(on_stop, 0) << "the arm never reached its stop";
  EXPECT_GT(clipped_ticks, 0) << "the envelope never held the force back";
  RecordProperty("v_max_m_per_s", std::to_string(v_max));
  RecordProperty("kinetic_energy_max_j", std::to_string(ke_max));
}

class ShippedCaseTest : public ::testing::TestWithParam<Behaviour> {};

// The kinematic-against-dynamic lessons drive the device past its envelope on purpose: heavy
// links flicked or swung at 0.5-0.6 m/s by a firm hand, a stop or a singularity wall pushed through. There
// the model asks for more than a Touch can render, so the force is clipped, and must be reported as such.
bool ExceedsTheDeviceOnPurpose(const std::string& file, const std::string& case_name) {
  const auto ends_with = [&](const char* tail) {
    const std::string t(tail);
    return file.size() >= t.size() && file.compare(file.size() - t.size(), t.size(), t) == 0;
  };
  return (ends_with("lesson_fivebar_dynamic.toml") && case_name == "flick") ||
         (ends_with("lesson_serial_dynamic.toml") && (case_name == "bend" || case_name == "slam"));
}

// Every case of every shipped scene with the scripted hand (Touch envelope): nothing clipped, and while the
// friction slides, the friction part of the force sent is F(d). The lessons that exceed the device on
// purpose instead report their clipping, and the force sent still never exceeds the peak force.
TEST_P(ShippedCaseTest, FrictionIsRenderedUnclippedOnEveryCase) {
  const Behaviour b = GetParam();
  const haptics::ForceEnvelope touch = haptics::TouchEnvelope();
  int runs = 0, over_envelope_runs = 0;
  for (const std::string& file : test::ShippedScenes()) {
    const Scene scene = Load(file);
    for (const StudyCase& c : scene.cases) {
      if (ExceedsTheDeviceOnPurpose(file, c.name)) {
        RunOptions o;
        o.case_name = c.name;
        o.mechanism = c.mechanism;
        o.behaviour = b;
        double sent_max = 0;
        o.on_tick = [&](const haptics::Snapshot& s) { sent_max = std::max(sent_max, s.f_D_sent.norm()); };
        const RunSummary sum = RunCase(scene, o);
        const std::string what = file + " " + c.name + ": " + SummaryJson(sum);
        EXPECT_LE(sent_max, touch.peak_force + kThirdLawTol) << what;
        if (sum.force_clipped_s > 0.0) {
          EXPECT_GT(sum.force_error_max_n, kFidelity * sum.friction_c_n) << what;  // reported, not hidden
        }
        ++over_envelope_runs;
        continue;
      }
      const double c_n = scene.Setup(c.mechanism).params.friction.c;
      RunOptions o;
      o.case_name = c.name;
      o.mechanism = c.mechanism;
      o.behaviour = b;
      long sliding = 0;
      double worst = 0;
      o.on_tick = [&](const haptics::Snapshot& s) {
        if (!s.engaged || !s.step.friction_sliding) return;
        ++sliding;
        const double sent_friction = (s.f_D_sent.head<2>() - s.step.f_coupler_W).norm();
        worst = std::max(worst, std::abs(sent_friction - s.step.friction_magnitude));
      };
      const RunSummary sum = RunCase(scene, o);
      const std::string what = file + " " + c.name + ": " + SummaryJson(sum);
      EXPECT_FALSE(sum.friction_fitted) << what;
      EXPECT_EQ(sum.friction_c_n, c_n) << what;
      EXPECT_EQ(sum.force_clipped_s, 0.0) << what;
      EXPECT_LE(worst, kFidelity * c_n) << what;
      ++runs;
    }
  }
  EXPECT_GE(runs, 6);
  EXPECT_EQ(over_envelope_runs, 3);  // the list above names cases that exist
}

INSTANTIATE_TEST_SUITE_P(Behaviours, ShippedCaseTest, ::testing::Values(Behaviour::kKinematic, Behaviour::kDynamic),
                         [](const auto& param_info) { return std::string(engine::ToString(param_info.param)); });

// The route of a case: the polyline origin -> waypoints -> target [m].
double RouteLength(const StudyCase& c) {
  double len = 0;
  Eigen::Vector2d prev = c.p_WOrigin;
  for (const Eigen::Vector2d& w : c.waypoints) {
    len += (w - prev).norm();
    prev = w;
  }
  return len + (c.p_WTarget - prev).norm();
}

// A slow hand creeping past a singularity and a fast one, in both behaviours: the stick-slip friction holds
// or slides without chatter. The path stays within 5 % of the route, and while E keeps its direction the
// friction part of the force sent (the force sent less the coupler's) never turns to push along E's motion:
// it opposes it, or is zero. (The coupler's part may: the dynamic linkage's inertia pulls the hand on a
// fast curve.) 4 x 4.3 million ticks at 0.1 mm/s: about 45 s of CPU.
TEST(ForceEnvelopeRunTest, NoChatterFromACreepingToAFastHand) {
  const Scene base = DefaultScene();
  for (const MechanismKind k : {MechanismKind::kSerial, MechanismKind::kFiveBar}) {
    for (const Behaviour b : {Behaviour::kKinematic, Behaviour::kDynamic}) {
      for (const double speed : {1e-4, 1e-3, 0.05, 0.5}) {
        Scene scene = base;
        const StudyCase* found = scene.FindCase("close", k);
        ASSERT_NE(found, nullptr);
        StudyCase& c = *const_cast<StudyCase*>(found);
        c.speed = speed;
        c.timeout = 2.0 * RouteLength(c) / speed + 10.0;
        const double c_n = scene.Setup(k).params.friction.c;
        RunOptions o;
        o.case_name = "close";
        o.mechanism = k;
        o.behaviour = b;
        long pushes = 0, moving = 0;
        Eigen::Vector2d v_prev = Eigen::Vector2d::Zero();
        o.on_tick = [&](const haptics::Snapshot& s) {
          const Eigen::Vector2d v = s.step.v_WE;
          // "Keeps its direction": moving at a fifth of the hand's speed or more, less than 60 deg from the
          // last tick's direction.
          const bool keeps = s.engaged && v.norm() > 0.2 * speed && v_prev.norm() > 0.2 * speed &&
                             v.normalized().dot(v_prev.normalized()) > 0.5;
          v_prev = v;
          if (!keeps) return;
          ++moving;
          const Eigen::Vector2d friction_sent = s.f_D_sent.head<2>() - s.step.f_coupler_W;
          if (friction_sent.dot(v.normalized()) > kFidelity * c_n) ++pushes;
        };
        const RunSummary sum = RunCase(scene, o);
        const std::string what = std::string(engine::ToString(k)) + " " + std::string(engine::ToString(b)) + " at " +
                                 std::to_string(speed) + " m/s: " + SummaryJson(sum);
        EXPECT_TRUE(sum.reached) << what;
        EXPECT_LE(sum.path_length_m, 1.05 * RouteLength(c)) << what;
        EXPECT_GT(moving, 100) << what;
        EXPECT_EQ(pushes, 0) << what;
      }
    }
  }
}

TEST(ForceEnvelopeRunTest, FrictionAboveTheContinuousForceIsFittedAndRenderedUnclipped) {
  Scene scene = DefaultScene();
  const haptics::ForceEnvelope touch = haptics::TouchEnvelope();
  const double c_scene = 2.0 * touch.continuous_force;
  scene.fivebar.params.friction.c = c_scene;
  const double c_fit = haptics::FitFrictionLaw(c_scene, touch).c_rendered;
  ASSERT_LT(c_fit, c_scene);
  RunOptions o;
  o.case_name = "close";
  o.mechanism = MechanismKind::kFiveBar;
  long sliding = 0;
  double worst = 0, f_max = 0;
  o.on_tick = [&](const haptics::Snapshot& s) {
    if (!s.engaged || !s.step.friction_sliding) return;
    ++sliding;
    // F(d) of the fitted law: c_fit / c_scene times the scene's law, shape kept.
    const double f_fit = c_fit / c_scene * mechanisms::FrictionMagnitude(scene.fivebar.params.friction, s.step.definer);
    const double sent_friction = (s.f_D_sent.head<2>() - s.step.f_coupler_W).norm();
    worst = std::max(worst, std::abs(sent_friction - f_fit));
    f_max = std::max(f_max, sent_friction);
  };
  const RunSummary sum = RunCase(scene, o);
  EXPECT_TRUE(sum.friction_fitted) << SummaryJson(sum);
  EXPECT_DOUBLE_EQ(sum.friction_c_n, c_fit);
  EXPECT_EQ(sum.force_clipped_s, 0.0) << SummaryJson(sum);
  EXPECT_GT(sliding, 100);
  EXPECT_LE(worst, kFidelity * c_fit) << SummaryJson(sum);
  EXPECT_GT(f_max, 0.5 * c_fit) << "the case never came near the singularity: it tests nothing";
  const std::string json = SummaryJson(sum);
  EXPECT_NE(json.find("\"friction_fitted\":true"), std::string::npos) << json;
}

}  // namespace
}  // namespace kinhaptics::scenes
