// Tests evaluation::TrialRecorder, the one place the runner, the GUI's evaluation and its compare ghost measure a
// trial: extremes, path, force fidelity and contacts from the samples given.
#include "kinhaptics/evaluation/trial_recorder.h"

#include <gtest/gtest.h>

#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::evaluation {
namespace {

haptics::Snapshot Sample(double time, const Eigen::Vector2d& p_WE, double definer) {
  haptics::Snapshot s;
  s.step.time = time;
  s.step.p_WE = p_WE;
  s.step.definer = definer;
  s.friction_fit.c_rendered = 1.0;  // a force error above 0.01 N counts as clipped
  s.force_limit = 3.3;              // the envelope's allowance: a Touch's peak force
  return s;
}

TEST(TrialRecorderTest, AllZeroUntilStartedThenExtremesOpen) {
  TrialRecorder r;
  EXPECT_EQ(r.metrics().index_min, 0);
  EXPECT_EQ(r.metrics().index_max, 0);
  r.Start(2.0, {0.1, 0.0});
  EXPECT_EQ(r.metrics().index_min, 1);  // any sample's definer lowers it
  EXPECT_EQ(r.metrics().index_max, 0);  // and raises this
  EXPECT_EQ(r.metrics().time_s, 0);
}

TEST(TrialRecorderTest, PathTimeAndExtremesFollowTheSamples) {
  TrialRecorder r;
  r.Start(2.0, {0.0, 0.0});
  r.Add(Sample(2.5, {0.3, 0.0}, 0.8), 0.5, -1);
  r.Add(Sample(3.0, {0.3, 0.4}, 0.2), 0.5, -1);
  const TrialMetrics& m = r.metrics();
  EXPECT_DOUBLE_EQ(m.time_s, 1.0);
  EXPECT_DOUBLE_EQ(m.path_length_m, 0.7);
  EXPECT_DOUBLE_EQ(m.index_min, 0.2);
  EXPECT_DOUBLE_EQ(m.index_max, 0.8);
  EXPECT_EQ(m.obstacle_penetration_max_m, 0);  // outside every obstacle: negative depth, max stays 0
  EXPECT_DOUBLE_EQ(r.SinceLast(3.25), 0.25);
  EXPECT_EQ(r.SinceLast(2.9), 0);  // an older sample stands for no time
}

TEST(TrialRecorderTest, ForceErrorCountsAsClippedAboveOnePercentOfC) {
  TrialRecorder r;
  r.Start(0.0, {0.0, 0.0});
  haptics::Snapshot s = Sample(0.001, {0.0, 0.0}, 1.0);
  s.f_D_command = {0.5, 0.0, 0.0};
  s.f_D_sent = {0.495, 0.0, 0.0};  // 5 mN off: within 1 % of c = 1 N
  r.Add(s, 0.001, 0);
  EXPECT_EQ(r.metrics().force_clipped_s, 0);
  s.step.time = 0.004;
  s.f_D_sent = {0.3, 0.0, 0.0};  // 0.2 N off: clipped for the 3 ms this sample stands for
  r.Add(s, 0.003, 0);
  EXPECT_DOUBLE_EQ(r.metrics().force_clipped_s, 0.003);
  EXPECT_DOUBLE_EQ(r.metrics().force_error_max_n, 0.2);
  EXPECT_DOUBLE_EQ(r.metrics().force_max_n, 0.495);
}

// force_error_max_n is what the hand missed of what the device could render: a coupler stretched against a
// stop wishes for 400 N, the envelope sends its 3.3 N allowance in that direction: clipped all the while,
// but nothing missed. A sent force short of what the allowance had room for is missed.
TEST(TrialRecorderTest, ForceErrorIsWhatTheHandMissedOfWhatTheDeviceCouldRender) {
  TrialRecorder r;
  r.Start(0.0, {0.0, 0.0});
  haptics::Snapshot s = Sample(0.001, {0.0, 0.0}, 1.0);
  s.f_D_command = {400.0, 0.0, 0.0};
  s.f_D_sent = {3.3, 0.0, 0.0};
  r.Add(s, 0.001, 0);
  EXPECT_DOUBLE_EQ(r.metrics().force_clipped_s, 0.001);
  EXPECT_NEAR(r.metrics().force_error_max_n, 0.0, 1e-12);
  s.step.time = 0.002;
  s.f_D_sent = {2.0, 0.0, 0.0};  // 1.3 N short of the allowance
  r.Add(s, 0.001, 0);
  EXPECT_NEAR(r.metrics().force_error_max_n, 1.3, 1e-12);
  s.step.time = 0.003;
  s.f_D_command = {0.0, 1.0, 0.0};
  s.f_D_sent = {0.0, 0.0, 0.0};  // force feedback off: the whole renderable force missed
  r.Add(s, 0.001, 0);
  EXPECT_NEAR(r.metrics().force_error_max_n, 1.3, 1e-12);
  s.f_D_command = {0.0, 5.0, 0.0};
  s.step.time = 0.004;
  r.Add(s, 0.001, 0);
  EXPECT_NEAR(r.metrics().force_error_max_n, 3.3, 1e-12);
}

TEST(TrialRecorderTest, AContactCountsOnceAtItsStart) {
  TrialRecorder r;
  r.Start(0.0, {0.0, 0.0});
  haptics::Snapshot s = Sample(0.001, {0.0, 0.0}, 1.0);
  for (int contact : {-1, 0, 0, -1, 1, -1}) {
    s.step.obstacle_contact = contact;
    r.Add(s, 0.001, contact >= 0 ? 2e-4 : -0.01);
  }
  EXPECT_EQ(r.metrics().obstacle_contacts, 2);
  EXPECT_DOUBLE_EQ(r.metrics().obstacle_penetration_max_m, 2e-4);
  EXPECT_FALSE(r.in_contact());
}

TEST(TrialRecorderTest, StartForgetsTheLastTrial) {
  TrialRecorder r;
  r.Start(0.0, {0.0, 0.0});
  r.Add(Sample(1.0, {1.0, 0.0}, 0.5), 1.0, 0.1);
  r.Start(5.0, {1.0, 0.0});
  EXPECT_EQ(r.metrics().path_length_m, 0);
  EXPECT_EQ(r.metrics().obstacle_penetration_max_m, 0);
  EXPECT_EQ(r.metrics().index_min, 1);
  r.AddMotion(6.0, {1.0, 0.5}, 0.9, 2.0);  // the compare ghost's way in: motion and force alone
  EXPECT_DOUBLE_EQ(r.metrics().time_s, 1.0);
  EXPECT_DOUBLE_EQ(r.metrics().path_length_m, 0.5);
  EXPECT_DOUBLE_EQ(r.metrics().force_max_n, 2.0);
}

}  // namespace
}  // namespace kinhaptics::evaluation
