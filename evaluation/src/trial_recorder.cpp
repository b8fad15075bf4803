// One trial's measurements, sample by sample (the runner's ticks, the GUI's frames).
#include "kinhaptics/evaluation/trial_recorder.h"

#include <algorithm>
#include <cmath>

#include "kinhaptics/haptics/servo_loop.h"

namespace kinhaptics::evaluation {

void TrialRecorder::Start(double time_s, const Eigen::Vector2d& p_WE) {
  metrics_ = TrialMetrics{};
  metrics_.index_min = 1;
  metrics_.index_max = 0;
  start_s_ = time_s;
  last_p_WE_ = p_WE;
  in_contact_ = false;
}

double TrialRecorder::SinceLast(double time_s) const { return std::max(0.0, time_s - start_s_ - metrics_.time_s); }

void TrialRecorder::AddMotion(double time_s, const Eigen::Vector2d& p_WE, double definer, double force_n) {
  TrialMetrics& m = metrics_;
  m.time_s = time_s - start_s_;
  m.index_min = std::min(m.index_min, definer);
  m.index_max = std::max(m.index_max, definer);
  m.path_length_m += (p_WE - last_p_WE_).norm();
  last_p_WE_ = p_WE;
  m.force_max_n = std::max(m.force_max_n, force_n);
}

void TrialRecorder::Add(const haptics::Snapshot& s, double dt, double penetration_m) {
  AddMotion(s.step.time, s.step.p_WE, s.step.definer, s.f_D_sent.norm());
  TrialMetrics& m = metrics_;
  // Clipped: the force sent is not the model's (the envelope cut it). Missed: what the hand did not get of
  // what the device could render, the model's force within this tick's allowance (a blocked coupler's
  // unreachable wish of hundreds of newtons is not a miss: no device renders it).
  const double clip = (s.f_D_sent - s.f_D_command).norm();
  if (clip > kForceClipFraction * s.friction_fit.c_rendered) m.force_clipped_s += dt;
  Eigen::Vector3d renderable = s.f_D_command;
  const double wish = renderable.norm();
  const double limit = std::max(0.0, s.force_limit);
  if (wish > limit) renderable *= limit / wish;
  const double missed = (s.f_D_sent - renderable).norm();
  if (std::isfinite(missed)) m.force_error_max_n = std::max(m.force_error_max_n, missed);
  // Contacts counted from the engine's report, at their start.
  const bool contact = s.step.obstacle_contact >= 0;
  if (contact && !in_contact_) ++m.obstacle_contacts;
  in_contact_ = contact;
  m.obstacle_penetration_max_m = std::max(m.obstacle_penetration_max_m, penetration_m);
  m.felt_c_n = s.friction_fit.c_rendered;
  m.felt_scale = s.friction_fit.scale();
}

}  // namespace kinhaptics::evaluation
