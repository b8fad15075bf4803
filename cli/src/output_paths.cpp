// The same-file check of every verb's inputs and outputs.
#include "output_paths.h"

#include <sys/stat.h>

#include <filesystem>
#include <system_error>

#include "kinhaptics/evaluation/results.h"

namespace kinhaptics::cli {
namespace {

// What a path names, to compare with another: the file's identity when it exists (links followed), else
// its canonical path (the folders' links followed; a file not yet made).
struct Identity {
  bool exists = false;
  bool skip = false;  // a character device or FIFO: not a file whose content could be lost
  dev_t dev = 0;
  ino_t ino = 0;
  std::string canonical;
  bool operator==(const Identity& o) const {
    if (exists != o.exists) return false;
    return exists ? dev == o.dev && ino == o.ino : canonical == o.canonical;
  }
};

Identity IdentityOf(const std::string& path) {
  Identity id;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    id.exists = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.skip = S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode) || S_ISSOCK(st.st_mode);
    return id;
  }
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  if (ec) p = path;
  // A dangling link names the file it would create.
  for (int hops = 0; hops < 40 && fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    const fs::path target = fs::read_symlink(p, ec);
    if (ec) break;
    p = target.is_absolute() ? target : p.parent_path() / target;
  }
  const fs::path c = fs::weakly_canonical(p, ec);
  id.canonical = (ec ? p.lexically_normal() : c).string();
  return id;
}

// What writing both would do, in words: "--trace would overwrite the trials --results appends to".
std::string Overwrites(const PathUse& a, const PathUse& b) {
  const PathUse& w = b.role == PathUse::kOutput ? b : a;  // the one that replaces the file
  const PathUse& o = &w == &b ? a : b;
  if (w.role != PathUse::kOutput) return w.flag + " and " + o.flag + " would both append to it";
  const char* what = o.role == PathUse::kInput ? "the file " : o.role == PathUse::kAppend ? "the trials " : "what ";
  const char* does = o.role == PathUse::kInput ? " reads" : o.role == PathUse::kAppend ? " records" : " writes";
  return w.flag + " would overwrite " + what + o.flag + does;
}

}  // namespace

std::optional<std::string> CheckPathUses(const std::vector<PathUse>& uses, bool force) {
  std::vector<Identity> ids;
  ids.reserve(uses.size());
  for (const PathUse& u : uses) {
    Identity none;
    none.skip = true;
    ids.push_back(u.path.empty() || u.path == "-" ? none : IdentityOf(u.path));
  }
  for (std::size_t i = 0; i < uses.size(); ++i) {
    if (ids[i].skip) continue;
    for (std::size_t j = i + 1; j < uses.size(); ++j) {
      if (ids[j].skip || !(ids[i] == ids[j])) continue;
      if (uses[i].role == PathUse::kInput && uses[j].role == PathUse::kInput) continue;
      return uses[i].flag + " and " + uses[j].flag + " name the same file (" + uses[j].path +
             "): " + Overwrites(uses[i], uses[j]) + "; nothing was run";
    }
  }
  if (!force) {
    for (const PathUse& u : uses) {
      if (u.role == PathUse::kOutput && !u.path.empty() && u.path != "-" && evaluation::IsResultsFile(u.path)) {
        return u.flag + ": " + u.path + " is a results file (recorded trials) that would be replaced; give --force " +
               "to replace it; nothing was run";
      }
    }
  }
  return std::nullopt;
}

}  // namespace kinhaptics::cli
