#include "kinhaptics/haptics/haply_pantograph.h"

#include <algorithm>
#include <cmath>

namespace kinhaptics::haptics {

mechanisms::FiveBar PantographAsFiveBar(const PantographGeometry& g) {
  mechanisms::FiveBar fb;
  fb.l0 = g.motor_spacing;
  fb.l1 = fb.l2 = g.proximal;
  fb.l3 = fb.l4 = g.distal;
  return fb;
}

std::optional<PantographPose> SolvePantograph(const mechanisms::FiveBar& fb, const Eigen::Vector2d& q) {
  if (!q.allFinite()) return std::nullopt;
  const auto c = mechanisms::SolveDirect(fb, q, +1);
  if (!c) return std::nullopt;
  PantographPose pose;
  pose.p_PE = mechanisms::EndEffectorPosition(fb, *c);
  pose.index_a = mechanisms::IndexA(*c);
  // A relative tolerance on det A = l3 l4 sin(t4 - t3): below it J = A^-1 B is not trusted.
  constexpr double kSingularSin = 1e-6;
  if (const auto j = mechanisms::Jacobian(fb, *c, kSingularSin * fb.l3 * fb.l4)) {
    pose.J = *j;
    pose.singular = !pose.J.allFinite();
  }
  if (pose.singular) pose.J.setZero();
  return pose;
}

namespace {

// The largest |J column| (dp/dq_i [m/rad]) over the box on an n x n grid; 0 when a point is out of reach or
// singular.
double WorstLever(const mechanisms::FiveBar& fb, const PantographBox& box, int n) {
  double worst_all = 0.0;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d p(0.5 * fb.l0 - box.half_width + 2.0 * box.half_width * i / (n - 1),
                              box.y_min + (box.y_max - box.y_min) * j / (n - 1));
      // The handle's motor angles: the working mode of the hAPI's assembly (elbows outside, (-, +)).
      const auto c = mechanisms::SolveInverse(fb, p, mechanisms::WorkingMode{-1, 1});
      if (!c) return 0.0;
      const auto pose = SolvePantograph(fb, c->Actuated());
      if (!pose || pose->singular) return 0.0;
      worst_all = std::max({worst_all, pose->J.col(0).norm(), pose->J.col(1).norm()});
    }
  }
  return std::isfinite(worst_all) ? worst_all : 0.0;
}

}  // namespace

double PantographForceLimit(const mechanisms::FiveBar& fb, const PantographBox& box, double tau_max, int n) {
  if (!(tau_max > 0.0) || n < 2) return 0.0;
  const double lever = WorstLever(fb, box, n);
  return lever > 0.0 ? tau_max / lever : 0.0;
}

double PantographCountStep(const mechanisms::FiveBar& fb, const PantographBox& box, double rad_per_count, int n) {
  if (!(rad_per_count > 0.0) || n < 2) return 0.0;
  return WorstLever(fb, box, n) * rad_per_count;
}

}  // namespace kinhaptics::haptics
