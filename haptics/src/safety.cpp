#include "kinhaptics/haptics/safety.h"

#include <algorithm>
#include <cmath>

namespace kinhaptics::haptics {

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
    : params_(params), dt_(dt), peak_(0), continuous_(0) {
  SetLimits(max_peak_force, max_continuous_force);
}

void ForceSafety::SetLimits(double max_peak_force, double max_continuous_force) {
  peak_ = std::isfinite(max_peak_force) ? std::max(0.0, max_peak_force) : 0.0;
  continuous_ = std::isfinite(max_continuous_force) ? std::clamp(max_continuous_force, 0.0, peak_) : 0.0;
  Reset();
}

void ForceSafety::Reset() {
  state_ = EngageState::kReleased;
  out_.setZero();
}

Eigen::Vector3d ForceSafety::Apply(const Eigen::Vector3d& f_cmd_in, bool held) {
  Eigen::Vector3d f_cmd = f_cmd_in;
  if (!f_cmd.allFinite()) {
    ++nonfinite_;
    f_cmd.setZero();
  }
  if (!held) {
    state_ = EngageState::kReleased;
    out_.setZero();
    over_time_ = std::max(0.0, over_time_ - dt_);
    return out_;
  }
  // Saturation limit of this tick: the peak while the over-continuous budget lasts; once spent, the
  // continuous force until the budget has refilled (it refills only while the command is within it).
  if (exhausted_ && over_time_ <= 0.0) exhausted_ = false;
  const double limit = exhausted_ ? continuous_ : peak_;
  const auto saturate = [&](const Eigen::Vector3d& f) -> Eigen::Vector3d {
    const double n = f.norm();
    if (n > limit) {
      ++saturated_;
      return f * (limit / n);
    }
    return f;
  };
  const Eigen::Vector3d target = saturate(f_cmd);
  if (state_ == EngageState::kReleased) state_ = EngageState::kWaiting;
  if (state_ == EngageState::kWaiting) {
    if (f_cmd.head<2>().norm() <= params_.engage_threshold) {
      state_ = EngageState::kRamping;
      ramp_elapsed_ = 0;
    } else {
      out_.setZero();
    }
  }
  if (state_ == EngageState::kRamping) {
    const double step = params_.ramp_rate * dt_;
    const Eigen::Vector3d delta = target - out_;
    const double n = delta.norm();
    if (n <= step) {
      out_ = target;
    } else {
      out_ += delta * (step / n);
    }
    ramp_elapsed_ += dt_;
    if (n <= step && ramp_elapsed_ >= params_.ramp_time) state_ = EngageState::kEngaged;
  } else if (state_ == EngageState::kEngaged) {
    out_ = target;
  }
  if (const double n = out_.norm(); n > limit) out_ *= limit / n;  // lowering a force is always allowed
  if (out_.norm() > continuous_) {
    over_time_ += dt_;
    if (over_time_ >= params_.peak_time) exhausted_ = true;
  } else if (f_cmd.norm() <= continuous_) {
    over_time_ = std::max(0.0, over_time_ - dt_);
  }
  return out_;
}

}  // namespace kinhaptics::haptics
