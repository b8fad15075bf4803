#include "kinhaptics/haptics/scripted_hand.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace kinhaptics::haptics {
namespace {

void RequirePositive(double v, const char* field) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    throw std::invalid_argument(std::string("scripted_hand.") + field + " must be > 0 and finite, got " +
                                std::to_string(v));
  }
}

}  // namespace

ScriptedHand::ScriptedHand(const ScriptedHandParams& params) : params_(params) {
  RequirePositive(params.mass, "mass");
  RequirePositive(params.stiffness, "stiffness");
  RequirePositive(params.speed, "speed");
  RequirePositive(params.max_lead, "max_lead");
  RequirePositive(params.dt, "dt");
  RequirePositive(params.max_continuous_force, "max_continuous_force");
  if (params.damping < 0.0 || !std::isfinite(params.damping)) {
    throw std::invalid_argument("scripted_hand.damping must be >= 0 and finite, got " + std::to_string(params.damping));
  }
  if (!(params.max_peak_force >= params.max_continuous_force) || !std::isfinite(params.max_peak_force)) {
    throw std::invalid_argument("scripted_hand.max_peak_force must be >= max_continuous_force, got " +
                                std::to_string(params.max_peak_force));
  }
  std::strncpy(info_.name, "scripted hand", sizeof(info_.name) - 1);
  info_.max_peak_force = params.max_peak_force;
  info_.max_continuous_force = params.max_continuous_force;
  info_.max_stiffness = 1e4;
  info_.workspace[0] = info_.workspace[1] = info_.workspace[2] = 1.0;
  info_.renders_force = true;
}

void ScriptedHand::SetPath(const std::vector<Eigen::Vector3d>& waypoints_D, const std::vector<double>& segment_speeds) {
  const std::size_t segments = waypoints_D.empty() ? 0 : waypoints_D.size() - 1;
  if (!segment_speeds.empty() && segment_speeds.size() != segments) {
    throw std::invalid_argument("scripted_hand.segment_speeds: expected one speed per segment (" +
                                std::to_string(segments) + "), got " + std::to_string(segment_speeds.size()));
  }
  for (double v : segment_speeds) RequirePositive(v, "segment_speeds");
  path_ = waypoints_D;
  speeds_ = segment_speeds.empty() ? std::vector<double>(segments, params_.speed) : segment_speeds;
  cumulative_.assign(path_.size(), 0.0);
  for (std::size_t i = 1; i < path_.size(); ++i) {
    cumulative_[i] = cumulative_[i - 1] + (path_[i] - path_[i - 1]).norm();
  }
  progress_ = 0;
  if (path_.empty()) {
    grip_ = false;
    target_ = p_D_;
    return;
  }
  p_D_ = target_ = path_.front();
  v_D_.setZero();
  grip_ = true;
}

bool ScriptedHand::Open() {
  open_ = true;
  return true;
}

void ScriptedHand::Close() { open_ = false; }

bool ScriptedHand::Read(DeviceState* state) {
  if (!open_) return false;
  state->p_D = p_D_;
  state->v_D = v_D_;
  state->buttons = grip_ ? 1u : 0u;
  return true;
}

bool ScriptedHand::WriteForce(const Eigen::Vector3d& f_D) {
  if (!open_) return false;
  const double dt = params_.dt;
  // Advance the target along the path, slower the farther the stylus lags behind.
  const double lead = (target_ - p_D_).norm();
  if (path_.size() >= 2 && lead < params_.max_lead) {
    std::size_t i = 1;  // the segment the target is on: the first whose end lies beyond progress_
    while (i + 1 < path_.size() && cumulative_[i] <= progress_) ++i;
    const double rate = speeds_[i - 1] * (1.0 - lead / params_.max_lead);
    progress_ = std::min(progress_ + rate * dt, cumulative_.back());
    while (i + 1 < path_.size() && cumulative_[i] < progress_) ++i;
    const double seg = cumulative_[i] - cumulative_[i - 1];
    const double s = seg > 0.0 ? (progress_ - cumulative_[i - 1]) / seg : 1.0;
    target_ = path_[i - 1] + s * (path_[i] - path_[i - 1]);
  }
  const Eigen::Vector3d f_ext = f_D.allFinite() ? f_D : Eigen::Vector3d::Zero();
  const Eigen::Vector3d f_hand = params_.stiffness * (target_ - p_D_) - params_.damping * v_D_;
  v_D_ += dt * (f_hand + f_ext) / params_.mass;  // semi-implicit Euler
  p_D_ += dt * v_D_;
  time_ += dt;
  return true;
}

bool ScriptedHand::done() const {
  if (path_.empty()) return false;
  return progress_ >= cumulative_.back() && (p_D_ - path_.back()).norm() <= params_.arrive_tol;
}

}  // namespace kinhaptics::haptics
