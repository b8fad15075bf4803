#include "kinhaptics/mechanisms/joint_limits.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace kinhaptics::mechanisms {

double UnwrapIntoRange(double q, const JointLimit& limit) {
  if (!limit.enabled) return q;
  const double mid = 0.5 * (limit.min + limit.max);
  return mid + WrapAngle(q - mid);
}

bool WithinLimit(double q, const JointLimit& limit) {
  if (!limit.enabled) return true;
  const double u = UnwrapIntoRange(q, limit);
  return u >= limit.min && u <= limit.max;
}

double JointLimitIndex(double q, const JointLimit& limit, double margin) {
  if (!limit.enabled) return 0.0;
  const double u = UnwrapIntoRange(q, limit);
  const double dist = std::min(u - limit.min, limit.max - u);
  if (dist <= 0.0) return 1.0;
  if (margin <= 0.0) return 0.0;
  return std::clamp(1.0 - dist / margin, 0.0, 1.0);
}

std::optional<std::string> ValidateJointLimit(const JointLimit& limit) {
  if (!limit.enabled) return std::nullopt;
  if (!std::isfinite(limit.min) || !std::isfinite(limit.max)) {
    std::ostringstream os;
    os << "must be finite, got [" << limit.min << ", " << limit.max << "]";
    return os.str();
  }
  if (!(limit.min < limit.max)) {
    std::ostringstream os;
    os << "needs min < max, got min " << limit.min << " and max " << limit.max;
    return os.str();
  }
  if (limit.max - limit.min > 2.0 * kPi) {
    std::ostringstream os;
    os << "spans more than 2 pi: [" << limit.min << ", " << limit.max << "]";
    return os.str();
  }
  return std::nullopt;
}

}  // namespace kinhaptics::mechanisms
