// libFuzzer target: the results reader and the appender on arbitrary bytes.
// Reader: every row it keeps, written back with FormatResultRow, reads back as the same row (so that appending
// never changes what report counts). Appender: a file holding the bytes, appended to, either is refused and
// left byte for byte as it was (never when the reader takes the file, unless it is of an older schema, which
// is read but never appended to), or keeps every row the reader counted before, the new row after them, and the
// bytes that were there as its start.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "kinhaptics/evaluation/results.h"
#include "kinhaptics/text/input_file.h"

namespace {

namespace kt = kinhaptics::text;
namespace ke = kinhaptics::evaluation;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void CheckAppend(const std::string& raw) {
  // In memory where the machine has it (/dev/shm: tmpfs, where the appender's fsync costs nothing).
  static const std::string path = std::string(::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp") +
                                  "/kinhaptics_fuzz_results_" + std::to_string(::getpid()) + ".csv";
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << raw;
  }
  ke::ResultsFile before;
  const bool readable = !ke::ParseResults(kt::NormalizeInputText(raw), "f.csv", &before).has_value();
  ke::TrialResult r;
  r.timestamp = "2026-12-24T12:00:00Z";
  r.participant = "fuzz";
  r.scene = "s.toml";
  r.case_name = "smooth";
  r.mechanism = "serial";
  r.device = "scripted";
  r.behaviour = "kinematic";
  r.time_s = 1.25;
  const auto e = ke::AppendResult(path, r);
  const std::string after_text = Slurp(path);
  if (e) {
    if (after_text != raw) __builtin_trap();  // refused: left alone
    // An older schema is read but never appended to (a file holds one schema).
    if (readable && e->find("(an older kinhaptics)") == std::string::npos) __builtin_trap();
    return;
  }
  if (after_text.compare(0, raw.size(), raw) != 0) __builtin_trap();  // appended, nothing rewritten
  ke::ResultsFile after;
  if (ke::ParseResults(kt::NormalizeInputText(after_text), "f.csv", &after)) __builtin_trap();
  if (readable) {
    if (after.rows.size() != before.rows.size() + 1) __builtin_trap();
    for (std::size_t i = 0; i < before.rows.size(); ++i) {
      if (ke::FormatResultRow(after.rows[i]) != ke::FormatResultRow(before.rows[i])) __builtin_trap();
    }
  }
  if (after.rows.empty() || ke::FormatResultRow(after.rows.back()) != ke::FormatResultRow(r)) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  // Twice: as given, and after the results header, so that the row parser sees most inputs.
  for (const std::string& text : {raw, ke::ResultsHeader() + "\n" + raw}) {
    ke::ResultsFile file;
    if (ke::ParseResults(kt::NormalizeInputText(text), "fuzz.csv", &file)) continue;
    if (file.problems.size() != static_cast<std::size_t>(file.skipped)) __builtin_trap();
    std::string again = ke::ResultsHeader() + "\n";
    for (const ke::TrialResult& r : file.rows) again += ke::FormatResultRow(r) + "\n";
    ke::ResultsFile back;
    if (ke::ParseResults(again, "again.csv", &back) || back.rows.size() != file.rows.size() || back.skipped != 0) {
      __builtin_trap();
    }
    for (std::size_t i = 0; i < back.rows.size(); ++i) {
      if (ke::FormatResultRow(back.rows[i]) != ke::FormatResultRow(file.rows[i])) __builtin_trap();
    }
  }
  CheckAppend(raw);
  CheckAppend(ke::ResultsHeader() + "\n" + raw);
  return 0;
}
