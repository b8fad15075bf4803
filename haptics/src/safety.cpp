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
    case EngageState::kReleased:
      return "released";
    case EngageState::kWaiting:
      return "waiting";
    case EngageState::kRamping:
      return "ramping";
    case EngageState::kEngaged:
      return "engaged";
  }
  return "unknown";
}

ForceSafety::ForceSafety(const SafetyParams& params, double dt, double max_peak_force, double max_continuous_force)
    : params_(params), dt_(dt) {
  SetLimits(max_peak_force, max_continuous_force);
}

void ForceSafety::SetLimits(double max_peak_force, double max_continuous_force) {
  ForceEnvelope e;
  e.peak_force = std::isfinite(max_peak_force) ? std::max(0.0, max_peak_force) : 0.0;
  e.continuous_force = std::isfinite(max_continuous_force) ? std::clamp(max_continuous_force, 0.0, e.peak_force) : 0.0;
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
  out_.setZero();  // a new device starts from zero (the old one was sent zero): no fade across devices
  fade_.setZero();
  fall_ref_.setZero();
}

void ForceSafety::Reset() {
  state_ = EngageState::kReleased;
  allowance_ = 0;
}

void ForceSafety::Reramp() {
  state_ = EngageState::kRamping;
  allowance_ = 0;
  ramp_elapsed_ = 0;
}

Eigen::Vector3d HoldFall(const Eigen::Vector3d& candidate, const Eigen::Vector3d& prev, double max_fall) {
  const double m = prev.norm();
  if (!(m > 0.0)) return candidate;
  const Eigen::Vector3d u = prev / m;
  // The force along the previous direction may fall to m - max_fall, no lower (below zero when m is less
  // than max_fall: a reversal passes through zero over as many ticks as its size needs).
  const double floor = m - max_fall;
  const double a = candidate.dot(u);
  if (a >= floor) return candidate;
  // The point of the segment from candidate to prev whose component along u is floor (a < floor < m).
  const double s = (floor - a) / (m - a);
  return candidate + s * (prev - candidate);
}

Eigen::Vector3d HoldFallWithin(const Eigen::Vector3d& candidate, const Eigen::Vector3d& prev, double max_fall,
                               double cap) {
  Eigen::Vector3d x = HoldFall(candidate, prev, max_fall);
  cap = std::max(0.0, cap);
  const double n = x.norm();
  if (!(n > cap)) return x;
  const double m = prev.norm();
  if (!(m > 0.0)) return x * (cap / n);
  // Keep the component along the previous direction (the fall rule), shrink the part across it.
  const Eigen::Vector3d u = prev / m;
  const double along = std::min(x.dot(u), cap);
  const Eigen::Vector3d across = x - x.dot(u) * u;
  const double room = std::sqrt(std::max(0.0, cap * cap - along * along));
  const double w = across.norm();
  return along * u + (w > room && w > 0.0 ? Eigen::Vector3d(across * (room / w)) : across);
}

void ForceSafety::FallLimited(const Eigen::Vector3d& candidate) {
  // Never above the envelope: the envelope's own limit falls at the same rate, so the cap only rounds here.
  out_ = HoldFallWithin(candidate, fall_ref_, envelope_.envelope().fall_rate * dt_, envelope_.limit());
  fade_ = out_ - candidate;
  if (fade_.isZero(0.0)) return;
  ++fades_;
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
    case EngageState::kWaiting:
      allowance_ = 0;
      break;
    case EngageState::kRamping:
      allowance_ = std::min(limit, out_.norm() + params_.ramp_rate * dt_);
      break;
    case EngageState::kEngaged:
      allowance_ = limit;
      break;
  }
  return allowance_;
}

Eigen::Vector3d ForceSafety::Admit(const Eigen::Vector3d& f_out_in, const Eigen::Vector3d& f_cmd_in, bool held,
                                   double used_norm, bool new_frame) {
  Eigen::Vector3d f_out = f_out_in;
  Eigen::Vector3d f_cmd = f_cmd_in;
  if (!f_out.allFinite() || !f_cmd.allFinite()) {
    ++nonfinite_;
    f_out.setZero();
    f_cmd.setZero();
    out_.setZero();  // safety first: zero at once, no fade from a force that led to a non-finite one
    fade_.setZero();
    fall_ref_.setZero();
  }
  if (state_ == EngageState::kReleased) state_ = EngageState::kWaiting;
  if (!held) {
    state_ = EngageState::kReleased;
    FallLimited(Eigen::Vector3d::Zero());
    if (new_frame) fall_ref_ = out_;
    envelope_.Update(out_.norm(), 0.0);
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
      FallLimited(Eigen::Vector3d::Zero());
      if (f_cmd.head<2>().norm() <= params_.engage_threshold) {
        state_ = EngageState::kRamping;
        ramp_elapsed_ = 0;
      }
      break;
    case EngageState::kRamping:
      FallLimited(f_out);
      ramp_elapsed_ += dt_;
      if (ramp_elapsed_ >= params_.ramp_time && f_cmd.norm() <= allowance_) state_ = EngageState::kEngaged;
      break;
    case EngageState::kEngaged:
      FallLimited(f_out);
      break;
  }
  if (new_frame) fall_ref_ = out_;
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
