#pragma once
// Private to mechanisms/: the checks that Validate() of both linkages share. Allocate only on error.
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace kinhaptics::mechanisms::internal {

/// "FIELD must be > 0 and finite [UNIT], got V" when v is not a positive finite number.
inline std::optional<std::string> CheckPositive(double v, const char* field, const char* unit) {
  if (std::isfinite(v) && v > 0.0) return std::nullopt;
  std::ostringstream os;
  os << field << " must be > 0 and finite [" << unit << "], got " << v;
  return os.str();
}

}  // namespace kinhaptics::mechanisms::internal
