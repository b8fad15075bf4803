#include "kinhaptics/mechanisms/fast_kinematics.h"

#include "kinhaptics/mechanisms/fast_atan2.h"

#include <algorithm>
#include <cmath>

namespace kinhaptics::mechanisms {
namespace {

// Same relative tolerances as serial_arm.cpp and five_bar.cpp, so that both give the same solution count.
constexpr double kBoundaryTol = 1e-12;
constexpr double kTangentTol = 1e-12;

// One leg: base c0, proximal r0 to the elbow, distal r1 to the point p. With u = (p - c0) / d and
// n = perp(u), the elbow is c0 + a u - s h n for leg sign s = sign sin(distal - proximal), so that
// proximal = phi - s alpha and distal = phi + s gamma, alpha = atan2(h, a), gamma = atan2(h, d - a).
// atan2 needs only the ratio of its arguments, so both are scaled by 2 d: with k = 2 d a = r0^2 - r1^2 + d^2
// and H = 2 d h = sqrt(4 d^2 r0^2 - k^2), alpha = atan2(H, k) and gamma = atan2(H, 2 d^2 - k): one square
// root and no division on the way to the angles.
struct LegAngles {
  double phi, alpha, gamma;
};

// The circle-intersection test of five_bar.cpp (h^2 >= -kTangentTol max(r0^2, r1^2)), scaled by 4 d^2.
// False for a NaN (a far point whose 4 d^2 r0^2 overflowed), as the unscaled test is for h^2 = -inf.
inline bool Intersects(double big_h2, double d2, double r0, double r1) {
  return big_h2 >= -kTangentTol * std::max(r0 * r0, r1 * r1) * 4.0 * d2;
}

std::optional<LegAngles> SolveLeg(double cx, double cy, double r0, double r1, double px, double py) {
  const double dx = px - cx, dy = py - cy;
  const double d2 = dx * dx + dy * dy;
  if (!(d2 > 0.0) || !std::isfinite(d2)) return std::nullopt;
  const double k = r0 * r0 - r1 * r1 + d2;
  const double big_h2 = 4.0 * d2 * r0 * r0 - k * k;
  if (!Intersects(big_h2, d2, r0, r1)) return std::nullopt;
  const double big_h = std::sqrt(std::max(0.0, big_h2));
  return LegAngles{Atan2(dy, dx), Atan2(big_h, k), Atan2(big_h, 2.0 * d2 - k)};
}

// WrapAngle for |a| < 3 pi (a sum of two atan2 results) without std::remainder, which costs as much as an
// atan2: within an ulp of WrapAngle.
inline double WrapNear(double a) {
  if (a > kPi) return a - 2.0 * kPi;
  if (a <= -kPi) return a + 2.0 * kPi;
  return a;
}

}  // namespace

std::array<std::optional<Eigen::Vector2d>, 2> SolveInverseBoth(const SerialArm& arm, const Eigen::Vector2d& p_WE) {
  std::array<std::optional<Eigen::Vector2d>, 2> out;
  const double r2 = p_WE.squaredNorm();
  const double c2 = (r2 - arm.l1 * arm.l1 - arm.l2 * arm.l2) / (2.0 * arm.l1 * arm.l2);
  if (!std::isfinite(c2) || c2 > 1.0 + kBoundaryTol || c2 < -1.0 - kBoundaryTol) return out;
  const double cc = std::clamp(c2, -1.0, 1.0);
  const double s = std::sqrt(std::max(0.0, 1.0 - cc * cc));
  const double t2 = Atan2(s, cc);
  const double phi = Atan2(p_WE.y(), p_WE.x());
  const double beta = Atan2(arm.l2 * s, arm.l1 + arm.l2 * cc);
  out[0] = Eigen::Vector2d(WrapNear(phi - beta), WrapNear(t2));
  out[1] = Eigen::Vector2d(WrapNear(phi + beta), WrapNear(-t2));
  return out;
}

std::array<std::optional<FiveBarConfig>, 4> SolveInverseAll(const FiveBar& fb, const Eigen::Vector2d& p_WE) {
  std::array<std::optional<FiveBarConfig>, 4> out;
  const auto leg1 = SolveLeg(0.0, 0.0, fb.l1, fb.l3, p_WE.x(), p_WE.y());
  if (!leg1) return out;
  const auto leg2 = SolveLeg(fb.l0, 0.0, fb.l2, fb.l4, p_WE.x(), p_WE.y());
  if (!leg2) return out;
  for (int k = 0; k < 4; ++k) {
    const double s1 = kWorkingModes[k].s1, s2 = kWorkingModes[k].s2;
    out[k] = FiveBarConfig{WrapNear(leg1->phi - s1 * leg1->alpha), WrapNear(leg2->phi - s2 * leg2->alpha),
                           WrapNear(leg1->phi + s1 * leg1->gamma), WrapNear(leg2->phi + s2 * leg2->gamma)};
  }
  return out;
}

std::array<std::optional<FiveBarConfig>, 2> SolveDirectBoth(const FiveBar& fb, const Eigen::Vector2d& q) {
  std::array<std::optional<FiveBarConfig>, 2> out;
  const double b1x = fb.l1 * std::cos(q.x()), b1y = fb.l1 * std::sin(q.x());
  const double b2x = fb.l0 + fb.l2 * std::cos(q.y()), b2y = fb.l2 * std::sin(q.y());
  // P = B1 + a u + m h n with u = (B2 - B1) / D, n = perp(u); m = +1 is assembly mode +1 (P left of B1 -> B2):
  // cross(P - B1, P - B2) = m h D. Then t3 = psi + m atan2(h, a), t4 = psi + m atan2(h, a - D), with both
  // atan2 arguments scaled by 2 D as in SolveLeg: k = 2 D a, H = 2 D h.
  const double dx = b2x - b1x, dy = b2y - b1y;
  const double d2 = dx * dx + dy * dy;
  if (!(d2 > 0.0) || !std::isfinite(d2)) return out;
  const double k = fb.l3 * fb.l3 - fb.l4 * fb.l4 + d2;
  const double big_h2 = 4.0 * d2 * fb.l3 * fb.l3 - k * k;
  if (!Intersects(big_h2, d2, fb.l3, fb.l4)) return out;
  const double big_h = std::sqrt(std::max(0.0, big_h2));
  const double psi = Atan2(dy, dx);
  const double g3 = Atan2(big_h, k), g4 = Atan2(big_h, k - 2.0 * d2);
  const double t1 = WrapAngle(q.x()), t2 = WrapAngle(q.y());
  out[0] = FiveBarConfig{t1, t2, WrapNear(psi + g3), WrapNear(psi + g4)};
  out[1] = FiveBarConfig{t1, t2, WrapNear(psi - g3), WrapNear(psi - g4)};
  return out;
}

}  // namespace kinhaptics::mechanisms
