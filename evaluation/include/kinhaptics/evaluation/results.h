#pragma once
/// The results log (paper section 4.4): one CSV row per trial, appended by the runner and the GUI, flushed
/// and fsync'ed before AppendResult returns, so a crash loses nothing already recorded. Reading keeps every
/// complete row of a file that was cut short (a last line without its newline counts only when whole).
///
/// The header (written when the file is new or empty) is a schema line and the columns:
///   #kinhaptics-results schema=3
///   timestamp,participant,scene,case,mechanism,device,force_feedback,behaviour,reached,time_s,index_min,
///   index_max,path_length_m,force_max_n,obstacle_contacts,obstacle_penetration_max_m,force_clipped_s,
///   force_error_max_n,friction_c_n,friction_scale
/// friction_c_n and friction_scale are the friction law the trial felt (TrialMetrics::felt_c_n, felt_scale).
/// Schema 1 (before schema versions) is a columns line alone, with the first 14 of these columns (up to
/// force_max_n), schema 2 the first 18 (up to force_error_max_n): both read (the later columns keep their
/// defaults), never appended to (new trials go to a new file, so that a file holds one schema); a newer
/// schema is refused with a line naming it.
/// Text fields are quoted ("...", "" for a quote) when they hold a comma or quote, and a line break in one is
/// written as a space, so that one row is one line; booleans are 0/1; numbers in their shortest form that
/// reads back as the same double, a figure that was not finite as an empty cell (read back as NaN, the row
/// kept and named). Appending keeps the file's line ends (LF or CRLF) and reads past a UTF-8 BOM, as the
/// reader does. A last line without its line end is a row when it is a whole, valid one (appending completes
/// it); otherwise a crash cut it short and appending first ends that line with ",cut-short" (so that it can
/// never read as complete), the new row on its own line. Reading drops a damaged line (cut short, unclosed
/// quote, garbage, a timestamp that is not a UTC calendar time, a mechanism, device or behaviour the program
/// does not know, a figure out of its range) naming it, and nothing else.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "kinhaptics/evaluation/trial_recorder.h"

namespace kinhaptics::evaluation {

/// One trial: who, what and how (the text columns and the flags) and what it measured (the TrialMetrics
/// columns time_s to friction_scale).
struct TrialResult : TrialMetrics {
  std::string timestamp;       ///< ISO 8601 UTC, e.g. 2026-12-13T10:53:14Z (UtcTimestamp())
  std::string participant;     ///< participant or session label (may be empty)
  std::string scene;           ///< scene file
  std::string case_name;       ///< study case name
  std::string mechanism;       ///< "serial" | "fivebar"
  std::string device;          ///< "mouse" | "stylus" | "haply" | "scripted" (haptics::ToString(DeviceKind))
  bool force_feedback = true;  ///< force feedback on (1) or off (0)
  std::string behaviour;       ///< "kinematic" | "dynamic"
  bool reached = false;        ///< the target was reached before the time-out
};

/// Longest time a row's time_s and force_clipped_s may hold [s]: the runner's longest run
/// (scenes::kMaxRunTimeout; runner.cpp asserts they agree).
inline constexpr double kMaxTrialTime = 1e6;

/// The schema version this kinhaptics writes, and the start of its line ("#kinhaptics-results schema=").
inline constexpr int kResultsSchemaVersion = 3;
inline constexpr const char* kResultsSchemaPrefix = "#kinhaptics-results schema=";
/// "#kinhaptics-results schema=N".
std::string ResultsSchemaLine(int version);
/// The columns line (no newline).
std::string ResultsColumns();
/// The header: the schema line, a newline, the columns line (no newline at the end).
std::string ResultsHeader();
/// One row (no newline); numbers with 17 significant digits so that reading gives the same doubles.
std::string FormatResultRow(const TrialResult& r);
/// Appends one row (and the header first when the file is new or empty), then fsyncs. A non-empty file whose
/// first line is not the header is left alone. Returns an error text naming the file on failure.
std::optional<std::string> AppendResult(const std::string& path, const TrialResult& r);

/// Whether trials can be appended to path: an existing file must be a results file (ReadResults' error
/// otherwise) open for writing, a new one needs a folder that takes it. The GUI checks a path as it is typed
/// in; `run` before the trial.
std::optional<std::string> CheckResultsFile(const std::string& path);

/// Whether path names an existing, non-empty results file (any schema): an output that would replace it is
/// refused unless asked (`--force`).
bool IsResultsFile(const std::string& path);

/// "YYYY-MM-DDTHH:MM:SSZ" with a real calendar date and time of day (2026-02-30 and 25:00:00 are not);
/// date_alone also takes "YYYY-MM-DD".
bool IsUtcTimestamp(std::string_view s, bool date_alone = false);

/// What ReadResults found.
struct ResultsFile {
  std::vector<TrialResult> rows;      ///< every complete, well-formed row, in file order
  int skipped = 0;                    ///< rows dropped: cut short (no newline at the end) or malformed
  std::vector<std::string> problems;  ///< "FILE:LINE: why" for each skipped row
  std::vector<std::string> notes;     ///< "FILE:LINE: what" for a kept row with a figure not measured
};
/// Reads a results file; an error text when it cannot be opened or its header is wrong.
std::optional<std::string> ReadResults(const std::string& path, ResultsFile* out);
/// Parses results text (name used in problems).
std::optional<std::string> ParseResults(const std::string& text, const std::string& name, ResultsFile* out);

/// Now as ISO 8601 UTC with seconds ("2026-12-13T10:53:14Z").
std::string UtcTimestamp();

}  // namespace kinhaptics::evaluation
