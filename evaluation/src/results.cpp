// The results CSV: append with fsync, read keeping every complete row.
#include "kinhaptics/evaluation/results.h"

#include "kinhaptics/haptics/device.h"
#include "kinhaptics/text/input_file.h"
#include "kinhaptics/text/number_text.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <sstream>
#include <string_view>

namespace kinhaptics::evaluation {
using text::CsvField;
using text::kMaxResultsFileBytes;
using text::NormalizeInputText;
using text::ParseNumberCell;
using text::ParseWholeNumber;
using text::ReadInputFile;
using text::SpecialFileKind;
namespace {

// text for a one-line message: control and non-ASCII bytes as '?', at most 160 characters.
std::string Printable(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    if (out.size() >= 160) {
      out += "...";
      break;
    }
    const auto u = static_cast<unsigned char>(ch);
    out.push_back(u >= 0x20 && u < 0x7f ? ch : '?');
  }
  return out;
}

// The shortest text that reads back as the same double; a non-finite figure as an empty cell (the reader
// keeps the row and names the figure as not measured).
std::string Number(double v) {
  if (!std::isfinite(v)) return {};
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v);
  return std::string(buf, res.ptr);
}

bool WriteAll(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// What AppendResult writes after a row that a crash cut short (the file did not end in a newline) before the
// new row: it ends that line, and makes sure the cut row can never read as a complete one (one field too many,
// or an empty last number, or an unclosed quote, wherever the cut fell).
constexpr const char* kCutRowEnd = ",cut-short\n";

// Splits one line (no newline) into CSV fields; false when a quote is left open at the line's end.
bool SplitLine(std::string_view line, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char ch = line[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        field += ch;
      }
    } else if (ch == '"') {
      quoted = true;
    } else if (ch == ',') {
      fields.push_back(field);
      field.clear();
    } else {
      field += ch;
    }
  }
  if (!field.empty() && field.back() == '\r') field.pop_back();
  fields.push_back(field);
  return !quoted;
}

bool ParseDouble(const std::string& s, double& v) {
  const std::optional<double> n = ParseNumberCell(s);
  if (n) v = *n;
  return n.has_value();
}

bool ParseBool(const std::string& s, bool& v) {
  if (s == "1" || s == "true") {
    v = true;
    return true;
  }
  if (s == "0" || s == "false") {
    v = false;
    return true;
  }
  return false;
}

}  // namespace

std::string ResultsSchemaLine(int version) { return kResultsSchemaPrefix + std::to_string(version); }

namespace {

// The columns, in file order: each one's name, how it is written and how it is read back. Header, writer and
// reader all go through this table, so a new column is one line here (and its field in TrialResult).
struct Column {
  enum Kind { kTimestamp, kText, kMechanism, kDevice, kBehaviour, kFlag, kNumber, kCount };
  const char* name;
  Kind kind;
  std::string TrialResult::*text = nullptr;
  bool TrialResult::*flag = nullptr;
  double TrialResult::*number = nullptr;
  int TrialResult::*count = nullptr;
  double hi = 0;  ///< kNumber: the largest value a trial can measure (the least is 0)
};
constexpr double kAnyFinite = std::numeric_limits<double>::max();
const Column kColumnTable[] = {
    {"timestamp", Column::kTimestamp, &TrialResult::timestamp},
    {"participant", Column::kText, &TrialResult::participant},
    {"scene", Column::kText, &TrialResult::scene},
    {"case", Column::kText, &TrialResult::case_name},
    {"mechanism", Column::kMechanism, &TrialResult::mechanism},
    {"device", Column::kDevice, &TrialResult::device},
    {"force_feedback", Column::kFlag, nullptr, &TrialResult::force_feedback},
    {"behaviour", Column::kBehaviour, &TrialResult::behaviour},
    {"reached", Column::kFlag, nullptr, &TrialResult::reached},
    {"time_s", Column::kNumber, nullptr, nullptr, &TrialResult::time_s, nullptr, kMaxTrialTime},
    {"index_min", Column::kNumber, nullptr, nullptr, &TrialResult::index_min, nullptr, 1.0},
    {"index_max", Column::kNumber, nullptr, nullptr, &TrialResult::index_max, nullptr, 1.0},
    {"path_length_m", Column::kNumber, nullptr, nullptr, &TrialResult::path_length_m, nullptr, kAnyFinite},
    {"force_max_n", Column::kNumber, nullptr, nullptr, &TrialResult::force_max_n, nullptr, kAnyFinite},
    // Schema 1 ends here (kSchema1ColumnCount).
    {"obstacle_contacts", Column::kCount, nullptr, nullptr, nullptr, &TrialResult::obstacle_contacts},
    {"obstacle_penetration_max_m", Column::kNumber, nullptr, nullptr, &TrialResult::obstacle_penetration_max_m, nullptr,
     kAnyFinite},
    {"force_clipped_s", Column::kNumber, nullptr, nullptr, &TrialResult::force_clipped_s, nullptr, kMaxTrialTime},
    {"force_error_max_n", Column::kNumber, nullptr, nullptr, &TrialResult::force_error_max_n, nullptr, kAnyFinite},
    // Schema 2 ends here (kSchema2ColumnCount): the felt friction law follows.
    {"friction_c_n", Column::kNumber, nullptr, nullptr, &TrialResult::felt_c_n, nullptr, kAnyFinite},
    {"friction_scale", Column::kNumber, nullptr, nullptr, &TrialResult::felt_scale, nullptr, 1.0},
};
constexpr int kColumns = static_cast<int>(std::size(kColumnTable));
constexpr int kSchema1ColumnCount = 14;
constexpr int kSchema2ColumnCount = 18;

std::string ColumnsLine(int n) {
  std::string out;
  for (int k = 0; k < n; ++k) {
    if (k > 0) out.push_back(',');
    out.append(kColumnTable[k].name);
  }
  return out;
}
// Schema 1's columns line: the first 14 of today's columns, with no schema line before it.
const std::string& Schema1Columns() {
  static const std::string line = ColumnsLine(kSchema1ColumnCount);
  return line;
}

std::string WriteCell(const Column& c, const TrialResult& r) {
  switch (c.kind) {
    case Column::kFlag:
      return (r.*c.flag) ? "1" : "0";
    case Column::kNumber:
      return Number(r.*c.number);
    case Column::kCount:
      return std::to_string(r.*c.count);
    default:
      return CsvField(r.*c.text);
  }
}

bool OneOf(const std::string& s, std::initializer_list<const char*> words) {
  for (const char* w : words) {
    if (s == w) return true;
  }
  return false;
}

// Reads one cell into r: "" when it was read, else what is wrong (naming the column and the cell as given).
// An empty number cell (a figure that was not finite when measured) reads as NaN and sets *unmeasured.
std::string ReadCell(const Column& c, const std::string& cell, TrialResult& r, bool* unmeasured) {
  const std::string got = " (got '" + Printable(cell) + "')";
  switch (c.kind) {
    case Column::kTimestamp:
      r.*c.text = cell;
      return IsUtcTimestamp(cell) ? "" : std::string(c.name) + " must be a UTC time YYYY-MM-DDTHH:MM:SSZ" + got;
    case Column::kText:
      r.*c.text = cell;
      return "";
    case Column::kMechanism:
      r.*c.text = cell;
      return OneOf(cell, {"serial", "fivebar"}) ? "" : std::string(c.name) + " must be serial or fivebar" + got;
    case Column::kDevice: {
      r.*c.text = cell;
      haptics::DeviceKind kind{};
      return haptics::ParseDeviceKind(cell, &kind)
                 ? ""
                 : std::string(c.name) + " must be mouse, scripted, stylus or haply" + got;
    }
    case Column::kBehaviour:
      r.*c.text = cell;
      return OneOf(cell, {"kinematic", "dynamic"}) ? "" : std::string(c.name) + " must be kinematic or dynamic" + got;
    case Column::kFlag:
      return ParseBool(cell, r.*c.flag) ? "" : std::string(c.name) + " is not 0 or 1";
    case Column::kNumber: {
      double& v = r.*c.number;
      if (cell.empty()) {
        v = std::numeric_limits<double>::quiet_NaN();
        *unmeasured = true;
        return "";
      }
      if (ParseDouble(cell, v) && v >= 0.0 && v <= c.hi) return "";
      std::ostringstream os;
      os << c.name << " must be a number in [0, " << c.hi << "]" << got;
      return os.str();
    }
    case Column::kCount: {
      double v = 0;
      if (!ParseDouble(cell, v) || !(v >= 0.0 && v <= 1e9)) {
        return std::string(c.name) + " must be a number in [0, 1e+09]" + got;
      }
      if (v != std::floor(v)) return std::string(c.name) + " is not a whole number";
      r.*c.count = static_cast<int>(v);
      return "";
    }
  }
  return "";
}

// Parses one row (no line end) of a file with `columns` columns into r: "" when it is a trial, else why not.
// *unmeasured: the columns whose figure was not measured (empty), for the reader's note.
std::string ParseRow(std::string_view line, int columns, TrialResult& r, std::string* unmeasured) {
  std::vector<std::string> fields;
  if (!SplitLine(line, fields)) return "malformed row (a quote is not closed)";
  if (static_cast<int>(fields.size()) != columns) {
    return "malformed row (" + std::to_string(fields.size()) + " fields, expected " + std::to_string(columns) + ")";
  }
  unmeasured->clear();
  for (int k = 0; k < columns; ++k) {
    bool empty = false;
    const std::string why = ReadCell(kColumnTable[k], fields[static_cast<std::size_t>(k)], r, &empty);
    if (!why.empty()) return why;
    if (empty) unmeasured->append(unmeasured->empty() ? "" : ", ").append(kColumnTable[k].name);
  }
  return "";
}

}  // namespace

bool IsUtcTimestamp(std::string_view s, bool date_alone) {
  const std::string_view pattern = s.size() == 10 && date_alone ? "dddd-dd-dd" : "dddd-dd-ddTdd:dd:ddZ";
  if (s.size() != pattern.size()) return false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const bool digit = s[i] >= '0' && s[i] <= '9';
    if (pattern[i] == 'd' ? !digit : s[i] != pattern[i]) return false;
  }
  const auto num = [&](std::size_t at, std::size_t n) {
    int v = 0;
    for (std::size_t i = at; i < at + n; ++i) v = v * 10 + (s[i] - '0');
    return v;
  };
  const int year = num(0, 4), month = num(5, 2), day = num(8, 2);
  if (month < 1 || month > 12 || day < 1) return false;
  const bool leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
  constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (day > kDays[month - 1] + (month == 2 && leap ? 1 : 0)) return false;
  if (s.size() == 10) return true;
  return num(11, 2) <= 23 && num(14, 2) <= 59 && num(17, 2) <= 59;  // no leap second: UTC clocks print :59
}

std::string ResultsColumns() { return ColumnsLine(kColumns); }

std::string ResultsHeader() { return ResultsSchemaLine(kResultsSchemaVersion) + "\n" + ResultsColumns(); }

std::string FormatResultRow(const TrialResult& r) {
  std::string s;
  for (const Column& c : kColumnTable) {
    if (&c != kColumnTable) s.push_back(',');
    s.append(WriteCell(c, r));
  }
  return s;
}

namespace {
// "PATH:1: not a kinhaptics results file (first line 'LINE')", LINE cut at 160 characters (past the header's
// length, so that a line that starts like the header still shows where it differs).
std::string NotAResultsFile(const std::string& path, std::string head) {
  const std::size_t eol = head.find_first_of("\r\n");
  if (eol != std::string::npos) head.resize(eol);
  return path + ":1: not a kinhaptics results file (first line '" + Printable(head) + "')";
}

// What the start of an existing file says about appending to it. head: its first bytes (at least the
// header's length + 2, or the whole file when shorter); size: the file's size [bytes].
enum class Head { kEmpty, kHeaderLine, kHeaderWithoutNewline, kCutInsideHeader, kOtherSchema, kForeign };
Head ClassifyHead(const std::string& head, std::uint64_t size) {
  const std::string header = ResultsHeader();
  if (size == 0) return Head::kEmpty;
  // Schema 1 (no schema line, the columns first) or a schema line of another version.
  const std::string& v1 = Schema1Columns();
  if (head.rfind(v1 + "\n", 0) == 0 || head.rfind(v1 + "\r\n", 0) == 0 || (head == v1 && size == v1.size())) {
    return Head::kOtherSchema;
  }
  if (head.rfind(kResultsSchemaPrefix, 0) == 0 && head.rfind(header, 0) != 0 && header.rfind(head, 0) != 0) {
    return Head::kOtherSchema;
  }
  if (head.rfind(header, 0) == 0) {
    const std::string rest = head.substr(header.size());
    if (rest.rfind("\n", 0) == 0 || rest.rfind("\r\n", 0) == 0) return Head::kHeaderLine;
    if (rest.empty() && size == header.size()) return Head::kHeaderWithoutNewline;
    return Head::kForeign;  // the header and more on its line: another format
  }
  // The whole file is the start of our header: a crash while the file was being created.
  if (size == head.size() && header.rfind(head, 0) == 0) return Head::kCutInsideHeader;
  return Head::kForeign;
}

std::size_t HeadBytes() { return ResultsHeader().size() + 2; }

// The schema version a file's head names: 1 for the bare columns line, N for a schema line "...schema=N",
// -1 when the line cannot be read.
int SchemaOf(const std::string& head) {
  if (head.rfind(Schema1Columns(), 0) == 0 && head.rfind(ResultsColumns(), 0) != 0) return 1;
  const std::size_t start = std::string(kResultsSchemaPrefix).size();
  if (head.size() < start) return -1;
  const std::string_view rest = std::string_view(head).substr(start);
  return ParseWholeNumber(rest.substr(0, rest.find_first_of("\r\n"))).value_or(-1);
}

// "PATH: results schema N ..." for a file of another schema version: read (schema 1, whose columns are
// today's) or refused, and never appended to, so that a file holds one schema.
std::string OtherSchema(const std::string& path, const std::string& head, bool appending) {
  const int v = SchemaOf(head);
  if (v < 0)
    return path + ":1: unreadable results schema line (expected '" + ResultsSchemaLine(kResultsSchemaVersion) + "')";
  if (v == kResultsSchemaVersion) return NotAResultsFile(path, head);  // our schema line, a broken columns line
  const std::string what = path + ": results schema " + std::to_string(v);
  if (v > kResultsSchemaVersion) {
    return what + " is newer than this kinhaptics reads (up to " + std::to_string(kResultsSchemaVersion) + ")" +
           (appending ? "; nothing appended" : "");
  }
  return what + " (an older kinhaptics); new trials go to a new file, so that a file holds one schema" +
         (appending ? "; nothing appended" : "");
}
}  // namespace

namespace {
// The start of an existing file as the reader sees it (ReadInputFile: a BOM dropped, CRLF read as LF), and
// the line end the file uses, which appended rows keep.
struct FileHead {
  std::string text;        ///< the first bytes, normalized
  std::uint64_t size = 0;  ///< the file's size less what normalizing dropped from those bytes
  bool crlf = false;       ///< the first line ends in CRLF
};
std::size_t RawHeadBytes() { return HeadBytes() + 8; }  // a BOM and a CR per header line more
FileHead MakeHead(const std::string& raw, std::uint64_t size) {
  FileHead h;
  h.text = NormalizeInputText(raw);
  h.size = size - (raw.size() - h.text.size());
  const std::size_t eol = raw.find('\n');
  h.crlf = eol != std::string::npos && eol > 0 && raw[eol - 1] == '\r';
  return h;
}

// The last line of a file that does not end in a line end (at most kTailBytes of it): what AppendResult reads
// to tell a complete row whose newline is missing (completed) from one a crash cut short (marked).
constexpr std::size_t kTailBytes = 64 * 1024;

// Whether the text after the file's last line end is one whole row of today's columns.
bool IsCompleteRow(std::string_view line) {
  TrialResult r;
  std::string unmeasured;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  // An empty figure at the end is what a cut through the last number leaves: not a whole row.
  return ParseRow(line, kColumns, r, &unmeasured).empty() && unmeasured.empty();
}
}  // namespace

std::optional<std::string> AppendResult(const std::string& path, const TrialResult& r) {
  // Nothing is written that the reader would drop: a row it refuses is a fault of the caller, named here.
  const std::string row = FormatResultRow(r);
  {
    TrialResult back;
    std::string unmeasured;
    if (const std::string why = ParseRow(row, kColumns, back, &unmeasured); !why.empty()) {
      return path + ": the trial's row would not read back (" + why + "); nothing appended";
    }
  }
  // O_NONBLOCK: a FIFO must not hold the trial up; it is refused below like every non-regular file.
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC | O_NONBLOCK | O_NOCTTY, 0644);
  if (fd < 0) return path + ": cannot open the results file for appending: " + std::strerror(errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return path + ": cannot read the results file: " + std::strerror(err);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return path + ": is " + SpecialFileKind(path) + ", not a results file; nothing appended";
  }
  std::string raw(RawHeadBytes(), '\0');
  const ssize_t n = st.st_size > 0 ? ::pread(fd, raw.data(), raw.size(), 0) : 0;
  raw.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  const FileHead head = MakeHead(raw, static_cast<std::uint64_t>(st.st_size));
  const std::string eol = head.crlf ? "\r\n" : "\n";
  // Never append rows to some other file (a mistyped path, another program's CSV); finish our own header
  // where a crash cut it short, so that the file stays one header line and rows.
  // Appends only (no operator+ chains): GCC 12 at -O3 warns falsely (-Wrestrict) on the temporaries.
  std::string text;
  switch (ClassifyHead(head.text, head.size)) {
    case Head::kEmpty:
      text.append(ResultsHeader()).push_back('\n');
      break;
    case Head::kHeaderLine: {
      // A new row always starts on its own line. A last line without its line end is completed when it is a
      // whole row (an editor dropped the final newline), else ended and marked as cut (a crash mid-write),
      // so that it can never read as complete.
      const std::size_t tail_size = std::min<std::uint64_t>(kTailBytes, static_cast<std::uint64_t>(st.st_size));
      std::string tail(tail_size, '\0');
      const ssize_t got = ::pread(fd, tail.data(), tail.size(), st.st_size - static_cast<off_t>(tail_size));
      tail.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
      if (!tail.empty() && tail.back() != '\n') {
        const std::size_t nl = tail.rfind('\n');
        const std::string_view last =
            nl == std::string::npos ? std::string_view() : std::string_view(tail).substr(nl + 1);
        if (nl != std::string::npos && IsCompleteRow(last)) {
          text.append(last.back() == '\r' ? "\n" : eol);
        } else {
          text.append(kCutRowEnd, std::strlen(kCutRowEnd) - 1).append(eol);
        }
      }
      break;
    }
    case Head::kHeaderWithoutNewline:
      text.append(eol);
      break;
    case Head::kCutInsideHeader:
      text.append(ResultsHeader(), head.text.size()).push_back('\n');
      break;
    case Head::kOtherSchema:
      ::close(fd);
      return OtherSchema(path, head.text, true);
    case Head::kForeign:
      ::close(fd);
      return NotAResultsFile(path, head.text) + "; nothing appended";
  }
  text.append(row).append(eol);
  // One write of the whole row (O_APPEND keeps concurrent appenders' rows whole), then fsync.
  const bool ok = WriteAll(fd, text) && ::fsync(fd) == 0;
  const int err = errno;
  ::close(fd);
  if (!ok) return path + ": cannot write the results file: " + std::strerror(err);
  return std::nullopt;
}

std::optional<std::string> CheckResultsFile(const std::string& path) {
  if (path.empty()) return std::string("results file: expected a file path, got ''");
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(path, ec)) {
    if (fs::is_directory(path, ec)) return path + ": is a folder, not a results file";
    const std::string kind = SpecialFileKind(path);  // before opening: a FIFO would block the open
    if (!kind.empty()) return path + ": is " + kind + ", not a results file";
    // Opened as AppendResult will open it (for writing), so that a read-only file is refused before the trial.
    const int fd = ::open(path.c_str(), O_RDWR | O_APPEND | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
    if (fd < 0) return path + ": cannot open the results file for appending: " + std::strerror(errno);
    struct stat st {};
    const bool stat_ok = ::fstat(fd, &st) == 0;
    std::string raw(RawHeadBytes(), '\0');  // a bounded read: the path may name some huge file
    const ssize_t n = stat_ok && st.st_size > 0 ? ::pread(fd, raw.data(), raw.size(), 0) : 0;
    const int err = errno;
    ::close(fd);
    if (!stat_ok || n < 0) return path + ": cannot read the results file: " + std::strerror(err);
    raw.resize(static_cast<std::size_t>(n));
    const FileHead head = MakeHead(raw, static_cast<std::uint64_t>(st.st_size));
    const Head head_kind = ClassifyHead(head.text, head.size);
    if (head_kind == Head::kForeign) return NotAResultsFile(path, head.text);
    if (head_kind == Head::kOtherSchema) return OtherSchema(path, head.text, false);
    return std::nullopt;
  }
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    return path + ": the folder " + parent.string() + " does not exist";
  }
  // A new file: its folder must take it (created and removed again, as the trial's row would create it).
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOCTTY, 0644);
  if (fd < 0) {
    if (errno == EEXIST) return std::nullopt;  // made meanwhile: AppendResult checks it again
    return path + ": cannot create the results file: " + std::strerror(errno);
  }
  ::close(fd);
  ::unlink(path.c_str());
  return std::nullopt;
}

bool IsResultsFile(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || st.st_size == 0) return false;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return false;
  std::string raw(RawHeadBytes(), '\0');
  const ssize_t n = ::pread(fd, raw.data(), raw.size(), 0);
  ::close(fd);
  if (n <= 0) return false;
  raw.resize(static_cast<std::size_t>(n));
  const FileHead head = MakeHead(raw, static_cast<std::uint64_t>(st.st_size));
  const Head kind = ClassifyHead(head.text, head.size);
  return kind == Head::kHeaderLine || kind == Head::kHeaderWithoutNewline || kind == Head::kOtherSchema ||
         kind == Head::kCutInsideHeader;
}

std::optional<std::string> ParseResults(const std::string& text, const std::string& name, ResultsFile* out) {
  *out = ResultsFile{};
  std::size_t pos = 0;
  // The same reading of the file's start as AppendResult and CheckResultsFile.
  const std::string head = text.substr(0, HeadBytes());
  switch (ClassifyHead(head, text.size())) {
    case Head::kEmpty:                 // a new, empty log
    case Head::kHeaderWithoutNewline:  // the header, no row yet
    case Head::kCutInsideHeader:       // cut by a crash inside the header: no complete row
      return std::nullopt;
    case Head::kForeign:
      return NotAResultsFile(name, head);
    case Head::kOtherSchema:
      // Schema 1 has today's first columns without the schema line, schema 2 all but the felt friction
      // law: read them (the later columns keep their defaults: 0, the friction scale 1); refuse a newer one.
      if (SchemaOf(head) != 1 && SchemaOf(head) != 2) return OtherSchema(name, head, false);
      break;
    case Head::kHeaderLine:
      break;
  }
  // One row per line (the writer never puts a line break inside a field): a damaged line is dropped alone.
  // Past the header: the schema line and the columns (schema 1: the columns alone).
  int line = SchemaOf(head) == 1 ? 1 : 2;
  const int schema = SchemaOf(head);
  const int columns = schema == 1 ? kSchema1ColumnCount : schema == 2 ? kSchema2ColumnCount : kColumns;
  for (int k = 0; k < line; ++k) pos = text.find('\n', pos) + 1;
  const std::string_view cut_end(kCutRowEnd, std::strlen(kCutRowEnd) - 1);
  while (pos < text.size()) {
    ++line;
    const std::size_t eol = text.find('\n', pos);
    const bool complete = eol != std::string::npos;
    const std::string_view row = std::string_view(text).substr(pos, complete ? eol - pos : std::string::npos);
    pos = complete ? eol + 1 : text.size();
    const bool marked_cut = row.size() >= cut_end.size() && row.substr(row.size() - cut_end.size()) == cut_end;
    if (row.empty()) continue;  // blank line
    TrialResult r;
    std::string unmeasured;
    std::string problem = marked_cut ? std::string("cut") : ParseRow(row, columns, r, &unmeasured);
    // A last line without its newline is a row when whole and valid with every figure given (a cut through
    // the last number leaves it empty); otherwise a crash cut it short.
    if (marked_cut || (!complete && (!problem.empty() || !unmeasured.empty()))) {
      // A last line without its newline counts when it is a whole row; one that is not, a crash cut short.
      ++out->skipped;
      out->problems.push_back(name + ":" + std::to_string(line) +
                              (complete ? ": row cut short (by a crash; later rows follow it), dropped"
                                        : ": row cut short (no newline), dropped"));
      continue;
    }
    if (!problem.empty()) {
      ++out->skipped;
      out->problems.push_back(name + ":" + std::to_string(line) + ": " + problem + ", dropped");
      continue;
    }
    if (!unmeasured.empty()) {
      out->notes.push_back(name + ":" + std::to_string(line) + ": " + unmeasured +
                           " not measured (not finite in the trial, written empty), the row kept");
    }
    // The writer ends every row in the same write as the row: a whole last row without its line end is
    // either an editor's doing or a crash that cut the last figure after one of its digits (0.123456 read as
    // 0.12), which no check of the row can tell apart. Kept (an append completes it), and said.
    if (!complete) {
      out->notes.push_back(name + ":" + std::to_string(line) +
                           ": the last row has no line end: kept, but its last figure may have been cut short "
                           "(by a crash mid-write)");
    }
    out->rows.push_back(std::move(r));
  }
  return std::nullopt;
}

std::optional<std::string> ReadResults(const std::string& path, ResultsFile* out) {
  std::string text;
  if (auto why = ReadInputFile(path, "results file", kMaxResultsFileBytes, &text)) {
    *out = ResultsFile{};
    return path + ": " + *why;
  }
  return ParseResults(text, path, out);
}

std::string UtcTimestamp() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace kinhaptics::evaluation
