// The CLI's number lists ("--lengths 0.2,0.15"): each item through ParseNumberText.
#include "cli_verbs.h"
#include "kinhaptics/text/number_text.h"

namespace kinhaptics::cli {
using text::ParseNumberText;

std::vector<double> ParseDoubleList(const std::string& text, std::size_t n, const std::string& flag) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string item = text.substr(start, comma - start);
    std::string why;
    const std::optional<double> v = ParseNumberText(item, &why);
    if (!v) {
      throw CLI::ValidationError(flag, "expected " + std::to_string(n) + " comma-separated numbers, got '" + text +
                                           "' (" + why + ")");
    }
    out.push_back(*v);
    start = comma + 1;
    if (comma == text.size()) break;
  }
  if (out.size() != n) {
    throw CLI::ValidationError(flag, "expected " + std::to_string(n) + " comma-separated numbers, got " +
                                         std::to_string(out.size()) + " in '" + text + "'");
  }
  return out;
}

}  // namespace kinhaptics::cli
