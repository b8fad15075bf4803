#pragma once
// Private to mechanisms/: the checks that Validate() of both linkages share. Allocate only on error.
#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

namespace kinhaptics::mechanisms::internal {

/// v as the shortest text that reads back as v: 10.0000001 stays "10.0000001" (a stream's 6 digits say "10").
inline std::string ExactText(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, r.ptr);
}

/// "must be > 0 and finite [UNIT], got V" when v is not a positive finite number.
inline std::optional<std::string> CheckPositive(double v, const char* unit) {
  if (std::isfinite(v) && v > 0.0) return std::nullopt;
  std::ostringstream os;
  os << "must be > 0 and finite [" << unit << "], got " << ExactText(v);
  return os.str();
}

/// Longest link accepted [m]: a teaching linkage is centimetres to a metre or two; far beyond, the maps, the
/// drawing and the stylus mapping stop meaning anything (and huge values overflow squares).
inline constexpr double kMaxLength = 10.0;

/// "must be > 0 and at most 10 [m], got V" unless 0 < v <= kMaxLength.
inline std::optional<std::string> CheckLength(double v) {
  if (std::isfinite(v) && v > 0.0 && v <= kMaxLength) return std::nullopt;
  std::ostringstream os;
  os << "must be > 0 and at most " << kMaxLength << " [m], got " << ExactText(v);
  return os.str();
}

}  // namespace kinhaptics::mechanisms::internal
