#pragma once
/// Stick-slip Coulomb friction without chatter (a friction proxy, after Hayward and Armstrong's model):
/// an anchor point F is tied to the moving point X by a stiff spring k [N/m]. While k |X - F| <= F(d) the
/// anchor stays (stiction: the hand is held); beyond it the anchor is dragged to distance F(d) / k behind X
/// (sliding: the force is exactly F(d), opposite to the motion). The force never flips sign at rest, and
/// F(d) = 0 lets X move freely. Pure arithmetic: no allocation, never throws.

#include <Eigen/Core>

namespace kinhaptics::engine {

struct FrictionProxyParams {
  double stiffness = 3000.0;  ///< anchor spring k [N/m]
  double damping = 2.0;       ///< damping on the stretch rate while stuck [N*s/m], smooths the hold
};

class FrictionProxy {
 public:
  explicit FrictionProxy(const FrictionProxyParams& params = {}) : params_(params) {}

  /// Puts the anchor on X (no force); call when catching or after a jump.
  void Reset(const Eigen::Vector2d& p_WX) {
    anchor_ = p_WX;
    stretch_prev_.setZero();
  }

  /// Friction force on X [N] in W for X at p_WX and friction magnitude f_max [N] >= 0; dt [s].
  Eigen::Vector2d Update(const Eigen::Vector2d& p_WX, double f_max, double dt);

  const Eigen::Vector2d& anchor() const { return anchor_; }
  /// True when the last update held X (stiction), false when it slid or when f_max was 0.
  bool stuck() const { return stuck_; }

 private:
  FrictionProxyParams params_;
  Eigen::Vector2d anchor_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d stretch_prev_ = Eigen::Vector2d::Zero();
  bool stuck_ = false;
};

}  // namespace kinhaptics::engine
