// Text typed by a person: std::from_chars with the reason spelled out (overflow, underflow, not finite, junk).
#include "kinhaptics/text/number_text.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <system_error>

namespace kinhaptics::text {
namespace {

// text without surrounding spaces and without one leading '+' (std::from_chars takes no '+'); nullopt when
// the '+' is followed by another sign.
std::optional<std::string_view> Core(std::string_view text) {
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.front()))) text.remove_prefix(1);
  while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') {
    text.remove_prefix(1);
    if (text.empty() || text.front() == '-' || text.front() == '+') return std::nullopt;
  }
  return text;
}

// Whether a decimal number out of a double's range is too large (true) or too close to zero: the power of ten
// of its first non-zero digit, from the digits before the point and the exponent.
bool TooLarge(std::string_view core) {
  if (!core.empty() && core.front() == '-') core.remove_prefix(1);
  const std::size_t e = core.find_first_of("eE");
  long exponent = 0;
  if (e != std::string_view::npos) {
    std::string_view digits = core.substr(e + 1);
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    const auto r = std::from_chars(digits.data(), digits.data() + digits.size(), exponent);
    if (r.ec == std::errc::result_out_of_range) return !digits.empty() && digits.front() != '-';
  }
  const std::string_view mantissa = core.substr(0, e);
  const std::size_t point = std::min(mantissa.find('.'), mantissa.size());
  const std::size_t first = mantissa.find_first_not_of("0.");
  if (first == std::string_view::npos) return false;
  const long power = first < point ? static_cast<long>(point - first) - 1 : -static_cast<long>(first - point);
  return power + exponent > 0;
}

}  // namespace

std::optional<double> ParseNumberText(std::string_view text, std::string* why) {
  // Built by appends: GCC 12 at -O3 warns (-Wrestrict, a known false positive) on "'" + std::string(...).
  std::string quoted;
  quoted.reserve(text.size() + 2);
  quoted += '\'';
  quoted += text;
  quoted += '\'';
  for (char& ch : quoted) {
    if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';  // one line, whatever was typed
  }
  const std::optional<std::string_view> core = Core(text);
  double v = 0;
  const auto r = core ? std::from_chars(core->data(), core->data() + core->size(), v) : std::from_chars_result{};
  if (!core || core->empty() || r.ptr != core->data() + core->size() || r.ec == std::errc::invalid_argument) {
    *why = quoted + " is not a number";
    return std::nullopt;
  }
  if (r.ec == std::errc::result_out_of_range) {
    *why = TooLarge(*core) ? quoted + " is too large for a double (at most about 1.8e308)"
                           : quoted + " is too close to zero for a double (a non-zero value needs |v| >= 2.2e-308)";
    return std::nullopt;
  }
  if (!std::isfinite(v)) {  // "nan", "inf" spelled out
    *why = quoted + " is not a finite number";
    return std::nullopt;
  }
  if (v != 0.0 && std::fpclassify(v) == FP_SUBNORMAL) {
    *why = quoted + " is too close to zero for a double (a non-zero value needs |v| >= 2.2e-308)";
    return std::nullopt;
  }
  return v;
}

std::optional<double> ParseNumberCell(std::string_view text) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::optional<int> ParseWholeNumber(std::string_view text) {
  int v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || r.ec != std::errc() || r.ptr != text.data() + text.size()) return std::nullopt;
  return v;
}

double RoundSignificant(double v, int digits) {
  char buf[40];
  const auto w = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, digits);
  double out = v;
  std::from_chars(buf, w.ptr, out);
  return out;
}

std::vector<std::string_view> SplitList(std::string_view text) {
  std::vector<std::string_view> parts;
  while (true) {
    const std::size_t comma = text.find(',');
    parts.push_back(text.substr(0, comma));
    if (comma == std::string_view::npos) break;
    text.remove_prefix(comma + 1);
  }
  return parts;
}

std::optional<std::vector<double>> ParseNumberList(std::string_view text, std::string* why) {
  std::vector<double> out;
  for (std::string_view part : SplitList(text)) {
    const std::optional<double> v = ParseNumberText(part, why);
    if (!v) return std::nullopt;
    out.push_back(*v);
  }
  return out;
}

std::string CsvField(std::string_view text) {
  std::string line(text);
  for (char& ch : line) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  if (line.find_first_of(",\"") == std::string::npos) return line;
  std::string out = "\"";
  for (char ch : line) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

}  // namespace kinhaptics::text
