#pragma once
/// Joint limits and the joint-limit index of CONVENTIONS.md (paper Fig. 3).

#include <optional>
#include <string>
#include <string_view>

#include "kinhaptics/mechanisms/frames.h"

namespace kinhaptics::mechanisms {

/// Range of one joint [rad]. Disabled limits let the joint turn freely.
struct JointLimit {
  bool enabled = false;
  double min = -kPi;  ///< lower stop [rad]
  double max = kPi;   ///< upper stop [rad]
  bool operator==(const JointLimit&) const = default;
};

/// The representation q + 2 k pi closest to the middle of the limit's range [rad] (q itself when disabled).
double UnwrapIntoRange(double q, const JointLimit& limit);

/// True when q [rad] lies within [min, max] (always true when disabled).
bool WithinLimit(double q, const JointLimit& limit);

/// Joint-limit index in [0, 1]: 0 farther than margin [rad] from both stops, rising linearly to 1 at a
/// stop, 1 beyond it: index = clamp(1 - dist / margin, 0, 1), dist = min(q - min, max - q). 0 when disabled.
double JointLimitIndex(double q, const JointLimit& limit, double margin);

/// What is wrong with the limit ("needs min < max, got min 1 and max -1"; the sentence after the limit's
/// name), nullopt when valid (min < max, both finite, max - min <= 2 pi). Allocates only on the error path.
std::optional<std::string> ValidateJointLimit(const JointLimit& limit);

}  // namespace kinhaptics::mechanisms
