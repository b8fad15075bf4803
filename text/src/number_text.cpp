// Numbers typed by a person: strtod with the reason spelled out (overflow, underflow, not finite, junk).
#include "kinhaptics/text/number_text.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace kinhaptics::text {

std::optional<double> ParseNumberText(const std::string& text, std::string* why) {
  std::string quoted = "'" + text + "'";
  for (char& ch : quoted) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';  // one line, whatever was typed
  }
  std::size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  const std::string core = text.substr(begin, end - begin);
  errno = 0;
  char* stop = nullptr;
  const double v = std::strtod(core.c_str(), &stop);
  if (core.empty() || stop != core.c_str() + core.size()) {
    *why = quoted + " is not a number";
    return std::nullopt;
  }
  if (errno != ERANGE && !std::isfinite(v)) {  // "nan", "inf" spelled out
    *why = quoted + " is not a finite number";
    return std::nullopt;
  }
  if (errno == ERANGE && std::abs(v) > 1.0) {
    *why = quoted + " is too large for a double (at most about 1.8e308)";
    return std::nullopt;
  }
  if (errno == ERANGE || (v != 0.0 && std::fpclassify(v) == FP_SUBNORMAL)) {
    *why = quoted + " is too close to zero for a double (a non-zero value needs |v| >= 2.2e-308)";
    return std::nullopt;
  }
  return v;
}

}  // namespace kinhaptics::text
