#include "kinhaptics/mechanisms/serial_arm.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "validation.h"

namespace kinhaptics::mechanisms {
namespace {

using internal::CheckLength;

}  // namespace

std::optional<ParamFault> Validate(const SerialArm& arm) {
  if (auto e = CheckLength(arm.l1)) return ParamFault{ParamId::kLength, 0, *e};
  if (auto e = CheckLength(arm.l2)) return ParamFault{ParamId::kLength, 1, *e};
  for (int j = 0; j < 2; ++j) {
    if (auto e = ValidateJointLimit(arm.limits[static_cast<std::size_t>(j)]))
      return ParamFault{ParamId::kJointLimit, j, *e};
  }
  if (auto e = internal::CheckPositive(arm.limit_margin, "rad")) return ParamFault{ParamId::kLimitMargin, -1, *e};
  return std::nullopt;
}

void ValidateOrThrow(const SerialArm& arm) {
  if (auto e = Validate(arm)) throw std::invalid_argument(ToString(*e));
}

Eigen::Vector2d ElbowPosition(const SerialArm& arm, const Eigen::Vector2d& q) {
  return {arm.l1 * std::cos(q.x()), arm.l1 * std::sin(q.x())};
}

Eigen::Vector2d EndEffectorPosition(const SerialArm& arm, const Eigen::Vector2d& q) {
  const double a = q.x() + q.y();
  return {arm.l1 * std::cos(q.x()) + arm.l2 * std::cos(a), arm.l1 * std::sin(q.x()) + arm.l2 * std::sin(a)};
}

std::optional<Eigen::Vector2d> SolveInverse(const SerialArm& arm, const Eigen::Vector2d& p_WE, int posture) {
  const double r2 = p_WE.squaredNorm();
  const double c2 = (r2 - arm.l1 * arm.l1 - arm.l2 * arm.l2) / (2.0 * arm.l1 * arm.l2);
  // Tolerance so points on the boundary circles (rounded) still solve, as the stretched / folded arm.
  constexpr double kBoundaryTol = 1e-12;
  if (!std::isfinite(c2) || c2 > 1.0 + kBoundaryTol || c2 < -1.0 - kBoundaryTol) return std::nullopt;
  const double cc = std::clamp(c2, -1.0, 1.0);
  const double s2 = (posture >= 0 ? 1.0 : -1.0) * std::sqrt(std::max(0.0, 1.0 - cc * cc));
  const double t2 = std::atan2(s2, cc);
  const double t1 = std::atan2(p_WE.y(), p_WE.x()) - std::atan2(arm.l2 * s2, arm.l1 + arm.l2 * cc);
  return Eigen::Vector2d(WrapAngle(t1), WrapAngle(t2));
}

Eigen::Matrix2d Jacobian(const SerialArm& arm, const Eigen::Vector2d& q) {
  const double a = q.x() + q.y();
  const double s1 = std::sin(q.x()), c1 = std::cos(q.x()), s12 = std::sin(a), c12 = std::cos(a);
  Eigen::Matrix2d j;
  j << -arm.l1 * s1 - arm.l2 * s12, -arm.l2 * s12, arm.l1 * c1 + arm.l2 * c12, arm.l2 * c12;
  return j;
}

double JacobianDeterminant(const SerialArm& arm, const Eigen::Vector2d& q) { return arm.l1 * arm.l2 * std::sin(q.y()); }

double SingularityIndex(const Eigen::Vector2d& q) { return std::abs(std::sin(q.y())); }

int Posture(const Eigen::Vector2d& q) { return ModeSign(std::sin(q.y())); }

double JointLimitIndex(const SerialArm& arm, const Eigen::Vector2d& q) {
  return std::max(JointLimitIndex(q.x(), arm.limits[0], arm.limit_margin),
                  JointLimitIndex(q.y(), arm.limits[1], arm.limit_margin));
}

bool WithinLimits(const SerialArm& arm, const Eigen::Vector2d& q) {
  return WithinLimit(q.x(), arm.limits[0]) && WithinLimit(q.y(), arm.limits[1]);
}

SerialInverseSolutions DistinctInverseSolutions(const SerialArm& arm, const Eigen::Vector2d& p_WE) {
  SerialInverseSolutions out;
  for (int posture : {1, -1}) {
    const auto q = SolveInverse(arm, p_WE, posture);
    if (!q) continue;
    if (out.count == 1 && std::abs(WrapAngle(q->x() - out.q[0].x())) <= kDoubleRootTol &&
        std::abs(WrapAngle(q->y() - out.q[0].y())) <= kDoubleRootTol) {
      out.singular[0] = true;
      continue;
    }
    out.q[static_cast<std::size_t>(out.count)] = *q;
    ++out.count;
  }
  return out;
}

}  // namespace kinhaptics::mechanisms
