// libFuzzer target: the results reader on arbitrary bytes, and a property: every row it keeps, written back
// with FormatResultRow, reads back as the same row (so that appending never changes what report counts).
#include <cstddef>
#include <cstdint>
#include <string>

#include "kinhaptics/scenes/input_file.h"
#include "kinhaptics/scenes/results.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ks = kinhaptics::scenes;
  const std::string raw(reinterpret_cast<const char*>(data), size);
  // Twice: as given, and after the results header, so that the row parser sees most inputs.
  for (const std::string& text : {raw, ks::ResultsHeader() + "\n" + raw}) {
    ks::ResultsFile file;
    if (ks::ParseResults(ks::NormalizeInputText(text), "fuzz.csv", &file)) continue;
    if (file.problems.size() != static_cast<std::size_t>(file.skipped)) __builtin_trap();
    std::string again = ks::ResultsHeader() + "\n";
    for (const ks::TrialResult& r : file.rows) again += ks::FormatResultRow(r) + "\n";
    ks::ResultsFile back;
    if (ks::ParseResults(again, "again.csv", &back) || back.rows.size() != file.rows.size() || back.skipped != 0) {
      __builtin_trap();
    }
    for (std::size_t i = 0; i < back.rows.size(); ++i) {
      if (ks::FormatResultRow(back.rows[i]) != ks::FormatResultRow(file.rows[i])) __builtin_trap();
    }
  }
  return 0;
}
