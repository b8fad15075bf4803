#include "kinhaptics/mechanisms/five_bar.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "validation.h"

namespace kinhaptics::mechanisms {
namespace {

using internal::CheckLength;

// The two intersections of circle (c0, r0) and circle (c1, r1); first is to the left of c0 -> c1.
// Tangent circles (within a relative tolerance) give the same point twice.
std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> IntersectCircles(const Eigen::Vector2d& c0, double r0,
                                                                            const Eigen::Vector2d& c1, double r1) {
  const Eigen::Vector2d d = c1 - c0;
  const double dist = d.norm();
  if (!(dist > 0.0) || !std::isfinite(dist)) return std::nullopt;  // coincident centres, or a point at infinity
  const double a = (r0 * r0 - r1 * r1 + dist * dist) / (2.0 * dist);
  double h2 = r0 * r0 - a * a;
  // Relative tolerance: a point on a boundary circle, rounded, must still assemble. Written so that a NaN
  // (dist * dist overflowed) is no intersection either.
  constexpr double kTangentTol = 1e-12;
  if (!(h2 >= -kTangentTol * std::max(r0 * r0, r1 * r1))) return std::nullopt;
  const double h = std::sqrt(std::max(0.0, h2));
  const Eigen::Vector2d u = d / dist;
  const Eigen::Vector2d n(-u.y(), u.x());
  const Eigen::Vector2d base = c0 + a * u;
  return std::make_pair(Eigen::Vector2d(base + h * n), Eigen::Vector2d(base - h * n));
}

double Angle(const Eigen::Vector2d& v) { return std::atan2(v.y(), v.x()); }

}  // namespace

std::optional<ParamFault> Validate(const FiveBar& fb) {
  const double lengths[] = {fb.l0, fb.l1, fb.l2, fb.l3, fb.l4};
  for (int i = 0; i < 5; ++i) {
    if (auto e = CheckLength(lengths[i])) return ParamFault{ParamId::kLength, i, *e};
  }
  for (int j = 0; j < 2; ++j) {
    if (auto e = ValidateJointLimit(fb.limits[static_cast<std::size_t>(j)]))
      return ParamFault{ParamId::kJointLimit, j, *e};
  }
  if (auto e = internal::CheckPositive(fb.limit_margin, "rad")) return ParamFault{ParamId::kLimitMargin, -1, *e};
  // |B1 B2| ranges over [dmin, dmax]; the distal links close the loop for |B1 B2| in [|l3 - l4|, l3 + l4].
  const double dmax = fb.l0 + fb.l1 + fb.l2;
  const double dmin = std::max({0.0, fb.l0 - fb.l1 - fb.l2, std::abs(fb.l1 - fb.l2) - fb.l0});
  if (dmin > fb.l3 + fb.l4 || dmax < std::abs(fb.l3 - fb.l4)) {
    std::ostringstream os;
    os << "(l0 " << fb.l0 << ", l1 " << fb.l1 << ", l2 " << fb.l2 << ", l3 " << fb.l3 << ", l4 " << fb.l4
       << ") cannot assemble: |B1 B2| spans [" << dmin << ", " << dmax << "] but the distal links need ["
       << std::abs(fb.l3 - fb.l4) << ", " << fb.l3 + fb.l4 << "]";
    return ParamFault{ParamId::kLength, -1, os.str()};
  }
  return std::nullopt;
}

void ValidateOrThrow(const FiveBar& fb) {
  if (auto e = Validate(fb)) throw std::invalid_argument(ToString(*e));
}

Eigen::Vector2d ElbowB1(const FiveBar& fb, double theta1) {
  return {fb.l1 * std::cos(theta1), fb.l1 * std::sin(theta1)};
}

Eigen::Vector2d ElbowB2(const FiveBar& fb, double theta2) {
  return {fb.l0 + fb.l2 * std::cos(theta2), fb.l2 * std::sin(theta2)};
}

Eigen::Vector2d EndEffectorPosition(const FiveBar& fb, const FiveBarConfig& c) {
  return ElbowB1(fb, c.theta1) + fb.l3 * Eigen::Vector2d(std::cos(c.theta3), std::sin(c.theta3));
}

std::optional<FiveBarConfig> SolveDirect(const FiveBar& fb, const Eigen::Vector2d& q, int assembly_mode) {
  const Eigen::Vector2d b1 = ElbowB1(fb, q.x());
  const Eigen::Vector2d b2 = ElbowB2(fb, q.y());
  const auto pts = IntersectCircles(b1, fb.l3, b2, fb.l4);
  if (!pts) return std::nullopt;
  FiveBarConfig c{WrapAngle(q.x()), WrapAngle(q.y()), 0, 0};
  auto fill = [&](const Eigen::Vector2d& p) {
    c.theta3 = WrapAngle(Angle(p - b1));
    c.theta4 = WrapAngle(Angle(p - b2));
  };
  fill(pts->first);
  if (AssemblyMode(c) != (assembly_mode >= 0 ? 1 : -1)) fill(pts->second);
  return c;
}

std::optional<FiveBarConfig> SolveInverse(const FiveBar& fb, const Eigen::Vector2d& p_WE, WorkingMode m) {
  const Eigen::Vector2d a1(0.0, 0.0), a2(fb.l0, 0.0);
  const auto legs1 = IntersectCircles(a1, fb.l1, p_WE, fb.l3);
  if (!legs1) return std::nullopt;
  const auto legs2 = IntersectCircles(a2, fb.l2, p_WE, fb.l4);
  if (!legs2) return std::nullopt;
  const int want1 = m.s1 >= 0 ? 1 : -1, want2 = m.s2 >= 0 ? 1 : -1;
  FiveBarConfig c;
  auto leg = [&](const Eigen::Vector2d& base, const std::pair<Eigen::Vector2d, Eigen::Vector2d>& elbows, int want,
                 double& proximal, double& distal) {
    proximal = Angle(elbows.first - base);
    distal = Angle(p_WE - elbows.first);
    if (ModeSign(std::sin(distal - proximal)) != want) {
      proximal = Angle(elbows.second - base);
      distal = Angle(p_WE - elbows.second);
    }
  };
  leg(a1, *legs1, want1, c.theta1, c.theta3);
  leg(a2, *legs2, want2, c.theta2, c.theta4);
  // atan2 may return exactly -pi; CONVENTIONS.md reports angles in (-pi, pi].
  c.theta1 = WrapAngle(c.theta1);
  c.theta2 = WrapAngle(c.theta2);
  c.theta3 = WrapAngle(c.theta3);
  c.theta4 = WrapAngle(c.theta4);
  return c;
}

Eigen::Matrix2d MatrixA(const FiveBar& fb, const FiveBarConfig& c) {
  Eigen::Matrix2d a;
  a << fb.l3 * std::cos(c.theta3), fb.l3 * std::sin(c.theta3), fb.l4 * std::cos(c.theta4), fb.l4 * std::sin(c.theta4);
  return a;
}

Eigen::Matrix2d MatrixB(const FiveBar& fb, const FiveBarConfig& c) {
  Eigen::Matrix2d b = Eigen::Matrix2d::Zero();
  b(0, 0) = fb.l1 * fb.l3 * std::sin(c.theta3 - c.theta1);
  b(1, 1) = fb.l2 * fb.l4 * std::sin(c.theta4 - c.theta2);
  return b;
}

std::optional<Eigen::Matrix2d> Jacobian(const FiveBar& fb, const FiveBarConfig& c, double tol) {
  const Eigen::Matrix2d a = MatrixA(fb, c);
  const double det = a.determinant();
  if (!(std::abs(det) > tol)) return std::nullopt;
  return Eigen::Matrix2d(a.inverse() * MatrixB(fb, c));
}

double DeterminantA(const FiveBar& fb, const FiveBarConfig& c) { return fb.l3 * fb.l4 * std::sin(c.theta4 - c.theta3); }

double DeterminantB(const FiveBar& fb, const FiveBarConfig& c) {
  return fb.l1 * fb.l2 * fb.l3 * fb.l4 * std::sin(c.theta3 - c.theta1) * std::sin(c.theta4 - c.theta2);
}

double IndexA(const FiveBarConfig& c) { return std::abs(std::sin(c.theta4 - c.theta3)); }

double IndexB(const FiveBarConfig& c) {
  return std::abs(std::sin(c.theta3 - c.theta1) * std::sin(c.theta4 - c.theta2));
}

WorkingMode GetWorkingMode(const FiveBarConfig& c) {
  return {ModeSign(std::sin(c.theta3 - c.theta1)), ModeSign(std::sin(c.theta4 - c.theta2))};
}

int AssemblyMode(const FiveBarConfig& c) { return ModeSign(std::sin(c.theta4 - c.theta3)); }

double JointLimitIndex(const FiveBar& fb, const FiveBarConfig& c) {
  return std::max(JointLimitIndex(c.theta1, fb.limits[0], fb.limit_margin),
                  JointLimitIndex(c.theta2, fb.limits[1], fb.limit_margin));
}

bool WithinLimits(const FiveBar& fb, const FiveBarConfig& c) {
  return WithinLimit(c.theta1, fb.limits[0]) && WithinLimit(c.theta2, fb.limits[1]);
}

namespace {
bool SameConfig(const FiveBarConfig& a, const FiveBarConfig& b) {
  for (double d : {a.theta1 - b.theta1, a.theta2 - b.theta2, a.theta3 - b.theta3, a.theta4 - b.theta4}) {
    if (std::abs(WrapAngle(d)) > kDoubleRootTol) return false;
  }
  return true;
}
// Adds c unless it equals a solution already listed, which then becomes a double root.
void AddDistinct(FiveBarSolutions& out, const FiveBarConfig& c) {
  for (int i = 0; i < out.count; ++i) {
    if (SameConfig(out.c[static_cast<std::size_t>(i)], c)) {
      out.singular[static_cast<std::size_t>(i)] = true;
      return;
    }
  }
  out.c[static_cast<std::size_t>(out.count)] = c;
  ++out.count;
}
}  // namespace

FiveBarSolutions DistinctDirectSolutions(const FiveBar& fb, const Eigen::Vector2d& q) {
  FiveBarSolutions out;
  for (int am : {1, -1}) {
    if (const auto c = SolveDirect(fb, q, am)) AddDistinct(out, *c);
  }
  return out;
}

FiveBarSolutions DistinctInverseSolutions(const FiveBar& fb, const Eigen::Vector2d& p_WE) {
  FiveBarSolutions out;
  for (const WorkingMode& m : kWorkingModes) {
    if (const auto c = SolveInverse(fb, p_WE, m)) AddDistinct(out, *c);
  }
  return out;
}

}  // namespace kinhaptics::mechanisms
