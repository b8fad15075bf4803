// The results CSV: append with fsync, read keeping every complete row.
#include "kinhaptics/scenes/results.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace kinhaptics::scenes {
namespace {

constexpr int kColumns = 14;

std::string Quote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char ch : s) {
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

// Splits one CSV record starting at pos; returns false when the text ends before the record's newline
// (a row cut short). pos moves past the newline.
bool SplitRecord(const std::string& text, std::size_t& pos, std::vector<std::string>& fields) {
  fields.clear();
  std::string field;
  bool quoted = false;
  std::size_t i = pos;
  while (i < text.size()) {
    const char ch = text[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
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
    } else if (ch == '\n') {
      if (!field.empty() && field.back() == '\r') field.pop_back();
      fields.push_back(field);
      pos = i + 1;
      return true;
    } else {
      field += ch;
    }
    ++i;
  }
  pos = text.size();
  return false;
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

std::string ResultsHeader() {
  return "timestamp,participant,scene,case,mechanism,device,force_feedback,behaviour,reached,time_s,index_min,"
         "index_max,path_length_m,force_max_n";
}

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
  return s;
}

namespace {
// "PATH:1: not a kinhaptics results file (first line 'LINE')", LINE cut at 60 characters.
std::string NotAResultsFile(const std::string& path, std::string head) {
  const std::size_t eol = head.find_first_of("\r\n");
  if (eol != std::string::npos) head.resize(eol);
  if (head.size() > 60) head = head.substr(0, 60) + "...";
  return path + ":1: not a kinhaptics results file (first line '" + head + "')";
}
}  // namespace

std::optional<std::string> AppendResult(const std::string& path, const TrialResult& r) {
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return path + ": cannot open the results file for appending: " + std::strerror(errno);
  struct stat st {};
  std::string text;
  if (::fstat(fd, &st) == 0 && st.st_size == 0) {
    text = ResultsHeader() + "\n";
  } else {
    // Never append rows to some other file (a mistyped path, another program's CSV): its first line must be
    // our header.
    const std::string want = ResultsHeader() + "\n";
    std::string got(want.size(), '\0');
    const ssize_t n = ::pread(fd, got.data(), got.size(), 0);
    if (n != static_cast<ssize_t>(want.size()) || got != want) {
      ::close(fd);
      got.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
      return NotAResultsFile(path, got) + "; nothing appended";
    }
  }
  text += FormatResultRow(r) + "\n";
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
    std::ifstream in(path, std::ios::binary);
    if (!in) return path + ": cannot open the results file: " + std::strerror(errno);
    std::string first;
    if (!std::getline(in, first)) return std::nullopt;  // empty: the header is written with the first row
    if (first != ResultsHeader()) return NotAResultsFile(path, first);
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
  if (text.empty()) return std::nullopt;  // a new, empty log: no rows
  if (!SplitRecord(text, pos, fields)) {
    // A file cut inside its header line holds no complete row.
    if (ResultsHeader().rfind(text, 0) == 0) return std::nullopt;
    return name + ":1: not a kinhaptics results file (expected the header " + ResultsHeader() + ")";
  }
  std::string header;
  for (std::size_t i = 0; i < fields.size(); ++i) header += (i ? "," : "") + fields[i];
  if (header != ResultsHeader()) {
    return name + ":1: not a kinhaptics results file (expected the header " + ResultsHeader() + ", got " + header +
           ")";
  }
  int line = 1;
  while (pos < text.size()) {
    ++line;
    const bool complete = SplitRecord(text, pos, fields);
    if (!complete) {
      ++out->skipped;
      out->problems.push_back(name + ":" + std::to_string(line) + ": row cut short (no newline), dropped");
      break;
    }
    if (fields.size() == 1 && fields[0].empty()) continue;  // blank line
    TrialResult r;
    bool ok = static_cast<int>(fields.size()) == kColumns;
    if (ok) {
      r.timestamp = fields[0];
      r.participant = fields[1];
      r.scene = fields[2];
      r.case_name = fields[3];
      r.mechanism = fields[4];
      r.device = fields[5];
      r.behaviour = fields[7];
      ok = ParseBool(fields[6], r.force_feedback) && ParseBool(fields[8], r.reached) &&
           ParseDouble(fields[9], r.time_s) && ParseDouble(fields[10], r.index_min) &&
           ParseDouble(fields[11], r.index_max) && ParseDouble(fields[12], r.path_length_m) &&
           ParseDouble(fields[13], r.force_max_n);
    }
    if (!ok) {
      ++out->skipped;
      out->problems.push_back(name + ":" + std::to_string(line) + ": malformed row (expected " +
                              std::to_string(kColumns) + " fields), dropped");
      continue;
    }
    out->rows.push_back(std::move(r));
  }
  return std::nullopt;
}

std::optional<std::string> ReadResults(const std::string& path, ResultsFile* out) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return path + ": cannot open the results file";
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseResults(ss.str(), path, out);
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
