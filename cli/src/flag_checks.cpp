// The checks of single flag values (flag_checks.h).
#include "flag_checks.h"

#include <cctype>
#include <optional>

#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/text/number_text.h"

namespace kinhaptics::cli {
namespace {

bool WholeNumber(const std::string& text, int* v) {
  const std::optional<int> n = text::ParseWholeNumber(text);
  if (n) *v = *n;
  return n.has_value();
}

}  // namespace

std::string SecondsCheck(const std::string& text) {
  std::string why;
  const std::optional<double> v = text::ParseNumberText(text, &why);
  if (!v || !(*v > 0.0) || !(*v <= kMaxFlagSeconds)) return "expected seconds in (0, 1e6], got '" + text + "'";
  return {};
}

std::string FramesCheck(const std::string& text) {
  int v = 0;
  if (WholeNumber(text, &v) && v >= 1 && v <= kMaxScreenshotFrames) return {};
  return "expected a whole number of frames from 1 to " + std::to_string(kMaxScreenshotFrames) + ", got '" + text + "'";
}

std::string ScreenshotCheck(const std::string& text) {
  if (text.empty()) return PathCheck(text);
  const std::size_t dot = text.rfind('.');
  const std::size_t slash = text.rfind('/');
  std::string ext =
      dot == std::string::npos || (slash != std::string::npos && dot < slash) ? std::string() : text.substr(dot);
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  if (ext == ".png" && text.size() > 4 && text[text.size() - 5] != '/') return {};
  return "expected a PNG file name ending in .png, got '" + text + "'";
}

std::string SinceCheck(const std::string& text) {
  return evaluation::IsUtcTimestamp(text, true)
             ? std::string()
             : "expected a UTC date YYYY-MM-DD or time YYYY-MM-DDTHH:MM:SSZ on the calendar, got '" + text + "'";
}

std::string PathCheck(const std::string& text) { return text.empty() ? "expected a file path, got ''" : std::string(); }

std::string NameCheck(const std::string& text) { return text.empty() ? "expected a case name, got ''" : std::string(); }

std::string SizeCheck(const std::string& text, int* w, int* h) {
  const std::string bad = "expected WxH with 64 <= W <= 3840 and 64 <= H <= 2160, got '" + text + "'";
  const std::size_t x = text.find('x');
  if (x == std::string::npos) return bad;
  if (!WholeNumber(text.substr(0, x), w) || !WholeNumber(text.substr(x + 1), h)) return bad;
  if (*w < 64 || *h < 64 || *w > 3840 || *h > 2160) return bad;
  return {};
}

}  // namespace kinhaptics::cli
