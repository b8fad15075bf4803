#include "kinhaptics/haptics/safety.h"

#include <algorithm>
#include <cmath>

namespace kinhaptics::haptics {
namespace {

// Relative slack of the guard: the engine's limited force may exceed the allowance by rounding only.
constexpr double kGuardSlack = 1e-12;

}  // namespace

std::string_view ToString(EngageState s) {
  switch (s) {
    case EngageState::kReleased: return "released";
    case EngageState::kWaiting: return "waiting";
    case EngageState::kRamping: return "ramping";
    case EngageState::kEngaged: return "engaged";
  }
  return "unknown";
}

ForceSafety::ForceSafety(const SafetyParams& params, double dt, double max_peak_force,
                         double max_continuous_force)
    : params_(params), dt_(dt) {
  SetLimits(max_peak_force, max_continuous_force);
}

void ForceSafety::SetLimits(double max_peak_force, double max_continuous_force) {
  ForceEnvelope e;
  e.peak_force = std::isfinite(max_peak_force) ? std::max(0.0, max_peak_force) : 0.0;
  e.continuous_force =
      std::isfinite(max_continuous_force) ? std::clamp(max_continuous_force, 0.0, e.peak_force) : 0.0;
  e.peak_time = params_.peak_time;
  SetEnvelope(e);
}

void ForceSafety::SetEnvelope(const ForceEnvelope& e) {
  ForceEnvelope env = e;
  if (!std::isfinite(env.peak_force) || env.peak_force < 0.0) env.peak_force = 0.0;
  if (!std::isfinite(env.continuous_force)) env.continuous_force = 0.0;
  env.continuous_force = std::clamp(env.continuous_force, 0.0, env.peak_force);
  if (!std::isfinite(env.peak_time) || env.peak_time < 0.0) env.peak_time = 0.0;
  if (!std::isfinite(env.fall_rate) || !(env.fall_rate > 0.0)) env.fall_rate = ForceEnvelope{}.fall_rate;
  params_.peak_time = env.peak_time;
  envelope_ = EnvelopeLimiter(env, dt_);
  Reset();
}

void ForceSafety::Reset() {
  state_ = EngageState::kReleased;
  out_.setZero();
  allowance_ = 0;
}

void ForceSafety::Reramp() {
  state_ = EngageState::kRamping;
  out_.setZero();
  allowance_ = 0;
  ramp_elapsed_ = 0;
}

double ForceSafety::Allowance(bool held) {
  if (!held) {
    allowance_ = 0;
    return allowance_;
  }
  if (state_ == EngageState::kReleased) state_ = EngageState::kWaiting;
  const double limit = envelope_.limit();
  switch (state_) {
    case EngageState::kReleased:
    case EngageState::kWaiting: allowance_ = 0; break;
    case EngageState::kRamping: allowance_ = std::min(limit, out_.norm() + params_.ramp_rate * dt_); break;
    case EngageState::kEngaged: allowance_ = limit; break;
  }
  return allowance_;
}

Eigen::Vector3d ForceSafety::Admit(const Eigen::Vector3d& f_out_in, const Eigen::Vector3d& f_cmd_in, bool held,
                                   double used_norm) {
  Eigen::Vector3d f_out = f_out_in;
  Eigen::Vector3d f_cmd = f_cmd_in;
  if (!f_out.allFinite() || !f_cmd.allFinite()) {
    ++nonfinite_;
    f_out.setZero();
    f_cmd.setZero();
  }
  if (state_ == EngageState::kReleased) state_ = EngageState::kWaiting;
  if (!held) {
    state_ = EngageState::kReleased;
    out_.setZero();
    envelope_.Update(0.0, 0.0);
    return out_;
  }
  if (const double n = f_out.norm(); n > allowance_ * (1.0 + kGuardSlack)) {
    ++guard_;
    f_out *= allowance_ / n;
  }
  if (state_ != EngageState::kWaiting && f_cmd.norm() > allowance_ * (1.0 + kGuardSlack)) ++saturated_;
  switch (state_) {
    case EngageState::kReleased:
    case EngageState::kWaiting:
      state_ = EngageState::kWaiting;
      out_.setZero();
      if (f_cmd.head<2>().norm() <= params_.engage_threshold) {
        state_ = EngageState::kRamping;
        ramp_elapsed_ = 0;
      }
      break;
    case EngageState::kRamping:
      out_ = f_out;
      ramp_elapsed_ += dt_;
      if (ramp_elapsed_ >= params_.ramp_time && f_cmd.norm() <= allowance_) state_ = EngageState::kEngaged;
      break;
    case EngageState::kEngaged: out_ = f_out; break;
  }
  const double sent = out_.norm();
  const double used = std::isfinite(used_norm) && used_norm >= sent ? std::min(used_norm, allowance_) : sent;
  envelope_.Update(std::max(used, sent), f_cmd.norm());
  return out_;
}

Eigen::Vector3d ForceSafety::Apply(const Eigen::Vector3d& f_cmd, bool held) {
  const double a = Allowance(held);
  Eigen::Vector3d f = f_cmd.allFinite() ? f_cmd : Eigen::Vector3d::Zero();
  if (const double n = f.norm(); n > a) f *= a / n;
  return Admit(f_cmd.allFinite() ? f : f_cmd, f_cmd, held);
}

}  // namespace kinhaptics::haptics
