// The CLI's number lists ("--lengths 0.2,0.15"): SplitList, each item through ParseNumberText.
#include "cli_verbs.h"
#include "kinhaptics/text/number_text.h"

namespace kinhaptics::cli {
using text::ParseNumberText;
using text::SplitList;

std::vector<double> ParseDoubleList(const std::string& text, std::size_t n, const std::string& flag) {
  std::vector<double> out;
  for (std::string_view item : SplitList(text)) {
    std::string why;
    const std::optional<double> v = ParseNumberText(item, &why);
    if (!v) {
      throw CLI::ValidationError(
          flag, "expected " + std::to_string(n) + " comma-separated numbers, got '" + text + "' (" + why + ")");
    }
    out.push_back(*v);
  }
  if (out.size() != n) {
    throw CLI::ValidationError(flag, "expected " + std::to_string(n) + " comma-separated numbers, got " +
                                         std::to_string(out.size()) + " in '" + text + "'");
  }
  return out;
}

}  // namespace kinhaptics::cli
