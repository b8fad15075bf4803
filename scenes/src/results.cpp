// The results CSV: append with fsync, read keeping every complete row.
#include "kinhaptics/scenes/results.h"

#include "kinhaptics/haptics/device.h"
#include "kinhaptics/scenes/input_file.h"
#include "kinhaptics/scenes/scene.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

namespace kinhaptics::scenes {
namespace {

constexpr int kColumns = 20;
// Schema 2's columns: today's less the felt friction law (friction_c_n, friction_scale).
constexpr int kSchema2ColumnCount = 18;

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

// A text field, quoted when it holds a comma or quote. A line break becomes a space: one row is one line, so
// that a damaged row (cut short, an unclosed quote) never takes the rows after it down with it.
std::string Quote(const std::string& s) {
  std::string text = s;
  for (char& ch : text) {
    if (ch == '\n' || ch == '\r') ch = ' ';
  }
  if (text.find_first_of(",\"") == std::string::npos) return text;
  std::string out = "\"";
  for (char ch : text) {
    if (ch == '"') out += '"';
    out += ch;
  }
  return out + "\"";
}

std::string Number(double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, 17);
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
  const char* end = s.data() + s.size();
  const auto res = std::from_chars(s.data(), end, v);
  return res.ec == std::errc() && res.ptr == end;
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
// Schema 1's columns line: the first 14 of today's columns, with no schema line before it.
constexpr const char* kSchema1Columns =
    "timestamp,participant,scene,case,mechanism,device,force_feedback,behaviour,reached,time_s,index_min,"
    "index_max,path_length_m,force_max_n";
constexpr int kSchema1ColumnCount = 14;
}  // namespace

std::string ResultsColumns() {
  return std::string(kSchema1Columns) +
         ",obstacle_contacts,obstacle_penetration_max_m,force_clipped_s,force_error_max_n,friction_c_n,friction_scale";
}

std::string ResultsHeader() { return ResultsSchemaLine(kResultsSchemaVersion) + "\n" + ResultsColumns(); }

std::string FormatResultRow(const TrialResult& r) {
  // Appends only (no operator+ chains): GCC 12 at -O3 warns falsely (-Wrestrict) on the temporaries.
  std::string s;
  for (const std::string* f : {&r.timestamp, &r.participant, &r.scene, &r.case_name, &r.mechanism, &r.device}) {
    s.append(Quote(*f));
    s.push_back(',');
  }
  s.push_back(r.force_feedback ? '1' : '0');
  s.push_back(',');
  s.append(Quote(r.behaviour));
  s.push_back(',');
  s.push_back(r.reached ? '1' : '0');
  for (double v : {r.time_s, r.index_min, r.index_max, r.path_length_m, r.force_max_n}) {
    s.push_back(',');
    s.append(Number(v));
  }
  s.push_back(',');
  s.append(std::to_string(r.obstacle_contacts));
  for (double v : {r.obstacle_penetration_max_m, r.force_clipped_s, r.force_error_max_n, r.felt_c_n, r.felt_scale}) {
    s.push_back(',');
    s.append(Number(v));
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
  const std::string v1 = kSchema1Columns;
  if (head.rfind(v1 + "\n", 0) == 0 || head.rfind(v1 + "\r\n", 0) == 0 || (head == v1 && size == v1.size())) {
    return Head::kOtherSchema;
  }
  if (head.rfind(kResultsSchemaPrefix, 0) == 0 && head.rfind(header, 0) != 0 &&
      header.rfind(head, 0) != 0) {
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
  if (head.rfind(kSchema1Columns, 0) == 0 && head.rfind(ResultsColumns(), 0) != 0) return 1;
  const std::size_t start = std::string(kResultsSchemaPrefix).size();
  int v = 0;
  const char* begin = head.data() + start;
  const char* end = head.data() + head.size();
  const auto res = std::from_chars(begin, end, v);
  if (res.ec != std::errc() || (res.ptr != end && *res.ptr != '\n' && *res.ptr != '\r')) return -1;
  return v;
}

// "PATH: results schema N ..." for a file of another schema version: read (schema 1, whose columns are
// today's) or refused, and never appended to, so that a file holds one schema.
std::string OtherSchema(const std::string& path, const std::string& head, bool appending) {
  const int v = SchemaOf(head);
  if (v < 0) return path + ":1: unreadable results schema line (expected '" + ResultsSchemaLine(kResultsSchemaVersion) + "')";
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

std::optional<std::string> AppendResult(const std::string& path, const TrialResult& r) {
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
  std::string head(HeadBytes(), '\0');
  const ssize_t n = st.st_size > 0 ? ::pread(fd, head.data(), head.size(), 0) : 0;
  head.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
  // Never append rows to some other file (a mistyped path, another program's CSV); finish our own header
  // where a crash cut it short, so that the file stays one header line and rows.
  // Appends only (no operator+ chains): GCC 12 at -O3 warns falsely (-Wrestrict) on the temporaries.
  std::string text;
  switch (ClassifyHead(head, static_cast<std::uint64_t>(st.st_size))) {
    case Head::kEmpty: text.append(ResultsHeader()).push_back('\n'); break;
    case Head::kHeaderLine: {
      // A new row always starts on its own line: after a row cut short by a crash (or anything else without
      // its newline), that line is first ended and marked as cut.
      char last = '\n';
      if (::pread(fd, &last, 1, st.st_size - 1) == 1 && last != '\n') text.append(kCutRowEnd);
      break;
    }
    case Head::kHeaderWithoutNewline: text.push_back('\n'); break;
    case Head::kCutInsideHeader: text.append(ResultsHeader(), head.size()).push_back('\n'); break;
    case Head::kOtherSchema:
      ::close(fd);
      return OtherSchema(path, head, true);
    case Head::kForeign:
      ::close(fd);
      return NotAResultsFile(path, head) + "; nothing appended";
  }
  text.append(FormatResultRow(r)).push_back('\n');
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
    std::ifstream in(path, std::ios::binary);
    if (!in) return path + ": cannot open the results file: " + std::strerror(errno);
    const std::uint64_t size = fs::file_size(path, ec);
    if (ec) return path + ": cannot read the results file: " + ec.message();
    std::string head(HeadBytes(), '\0');  // a bounded read: the path may name some huge file
    in.read(head.data(), static_cast<std::streamsize>(head.size()));
    head.resize(static_cast<std::size_t>(in.gcount()));
    const Head head_kind = ClassifyHead(head, size);
    if (head_kind == Head::kForeign) return NotAResultsFile(path, head);
    if (head_kind == Head::kOtherSchema) return OtherSchema(path, head, false);
    return std::nullopt;
  }
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() && !fs::is_directory(parent, ec)) {
    return path + ": the folder " + parent.string() + " does not exist";
  }
  return std::nullopt;
}

std::optional<std::string> ParseResults(const std::string& text, const std::string& name, ResultsFile* out) {
  *out = ResultsFile{};
  std::size_t pos = 0;
  std::vector<std::string> fields;
  // The same reading of the file's start as AppendResult and CheckResultsFile.
  const std::string head = text.substr(0, HeadBytes());
  switch (ClassifyHead(head, text.size())) {
    case Head::kEmpty:                  // a new, empty log
    case Head::kHeaderWithoutNewline:   // the header, no row yet
    case Head::kCutInsideHeader:        // cut by a crash inside the header: no complete row
      return std::nullopt;
    case Head::kForeign: return NotAResultsFile(name, head);
    case Head::kOtherSchema:
      // Schema 1 has today's first columns without the schema line, schema 2 all but the felt friction
      // law: read them; refuse a newer one.
      if (SchemaOf(head) != 1 && SchemaOf(head) != 2) return OtherSchema(name, head, false);
      break;
    case Head::kHeaderLine: break;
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
    if (!complete || marked_cut) {
      ++out->skipped;
      out->problems.push_back(name + ":" + std::to_string(line) +
                              (complete ? ": row cut short (by a crash; later rows follow it), dropped"
                                        : ": row cut short (no newline), dropped"));
      continue;
    }
    const bool closed = SplitLine(row, fields);
    if (fields.size() == 1 && fields[0].empty()) continue;  // blank line
    TrialResult r;
    std::string problem;
    if (!closed) {
      problem = "malformed row (a quote is not closed)";
    } else if (static_cast<int>(fields.size()) != columns) {
      problem = "malformed row (" + std::to_string(fields.size()) + " fields, expected " + std::to_string(columns) + ")";
    } else {
      r.timestamp = fields[0];
      r.participant = fields[1];
      r.scene = fields[2];
      r.case_name = fields[3];
      r.mechanism = fields[4];
      r.device = fields[5];
      r.behaviour = fields[7];
      double contacts = 0;
      // Each value parsed and within what a trial can measure; the first that is not is named.
      struct Number {
        const char* column;
        double* value;
        double lo, hi;
      } numbers[] = {{"time_s", &r.time_s, 0.0, kMaxRunTimeout},
                     {"index_min", &r.index_min, 0.0, 1.0},
                     {"index_max", &r.index_max, 0.0, 1.0},
                     {"path_length_m", &r.path_length_m, 0.0, 1e6},
                     {"force_max_n", &r.force_max_n, 0.0, 1e6},
                     {"obstacle_contacts", &contacts, 0.0, 1e9},
                     {"obstacle_penetration_max_m", &r.obstacle_penetration_max_m, 0.0, 1e6},
                     {"force_clipped_s", &r.force_clipped_s, 0.0, kMaxRunTimeout},
                     {"force_error_max_n", &r.force_error_max_n, 0.0, 1e6},
                     {"friction_c_n", &r.felt_c_n, 0.0, 1e6},
                     {"friction_scale", &r.felt_scale, 0.0, 1.0}};
      // Schema 1 rows end at force_max_n, schema 2 rows at force_error_max_n; the later columns keep their
      // defaults (0; the friction scale 1, the law not recorded).
      const int numeric = columns - 9;
      haptics::DeviceKind kind{};
      if (!haptics::ParseDeviceKind(r.device, &kind)) {
        problem = "device must be mouse, scripted, stylus or haply (got '";
        problem += Printable(r.device);
        problem += "')";
      }
      if (problem.empty() && !ParseBool(fields[6], r.force_feedback)) problem = "force_feedback is not 0 or 1";
      if (problem.empty() && !ParseBool(fields[8], r.reached)) problem = "reached is not 0 or 1";
      for (int k = 0; k < numeric && problem.empty(); ++k) {
        const std::string& cell = fields[9 + static_cast<std::size_t>(k)];
        const Number& n = numbers[k];
        if (!ParseDouble(cell, *n.value) || !(*n.value >= n.lo && *n.value <= n.hi)) {
          std::ostringstream os;
          os << n.column << " must be a number in [" << n.lo << ", " << n.hi << "] (got '" << Printable(cell) << "')";
          problem = os.str();
        }
      }
      if (problem.empty() && contacts != std::floor(contacts)) problem = "obstacle_contacts is not a whole number";
      r.obstacle_contacts = static_cast<int>(contacts);
    }
    if (!problem.empty()) {
      ++out->skipped;
      out->problems.push_back(name + ":" + std::to_string(line) + ": " + problem + ", dropped");
      continue;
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

}  // namespace kinhaptics::scenes
