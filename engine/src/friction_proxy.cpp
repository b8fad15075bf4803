#include "kinhaptics/engine/friction_proxy.h"

#include <cmath>

namespace kinhaptics::engine {

Eigen::Vector2d FrictionProxy::Update(const Eigen::Vector2d& p_WX, double f_max, double dt) {
  if (!p_WX.allFinite()) {
    stuck_ = false;
    return Eigen::Vector2d::Zero();
  }
  if (!(f_max > 0.0) || !std::isfinite(f_max)) {
    anchor_ = p_WX;
    stretch_prev_.setZero();
    stuck_ = false;
    return Eigen::Vector2d::Zero();
  }
  const double k = params_.stiffness;
  const double reach = f_max / k;  // the stretch at which the hand breaks away [m]
  Eigen::Vector2d stretch = p_WX - anchor_;
  const double len = stretch.norm();
  if (len > reach) {
    // Sliding: drag the anchor so it trails X by exactly the breakaway distance.
    stretch *= reach / len;
    anchor_ = p_WX - stretch;
    stuck_ = false;
    stretch_prev_ = stretch;
    return -k * stretch;
  }
  stuck_ = true;
  Eigen::Vector2d f = -k * stretch;
  if (dt > 0.0) f -= params_.damping * (stretch - stretch_prev_) / dt;
  stretch_prev_ = stretch;
  const double n = f.norm();
  if (n > f_max) f *= f_max / n;  // the hold never pushes harder than F(d)
  return f;
}

}  // namespace kinhaptics::engine
