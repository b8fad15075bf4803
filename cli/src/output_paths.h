#pragma once
// Private to cli/: the one check every verb runs before it does anything, so that no output overwrites an
// input or another output of the same command, and no output replaces a results file unasked.
#include <optional>
#include <string>
#include <vector>

namespace kinhaptics::cli {

/// A path a flag names, and what the command does with it.
struct PathUse {
  enum Role { kInput, kOutput, kAppend };  ///< read; written from scratch (replaced); appended to (results)
  std::string flag;                        ///< as the user typed it: "--trace", "scene", "--results"
  std::string path;                        ///< "" (not given) and "-" (stdout) are skipped
  Role role = kInput;
};

/// nullopt when the paths are safe to use; otherwise the one line to print after "kinhaptics: " (exit 2):
/// - two paths name one file, at least one of them written (kOutput or kAppend): "--results and --trace
///   name the same file (R.csv): --trace would overwrite the trials --results records; nothing was run". Files are
///   compared by identity after following links (st_dev, st_ino); an output that does not exist yet by its canonical
///   path. Inputs read twice are fine; character devices and FIFOs (/dev/null, /dev/stdout) are not files to lose and
///   are skipped.
/// - a kOutput that would replace an existing results file, unless force: "--trace: R.csv is a results file
///   (recorded trials); it would be replaced: give --force to replace it".
std::optional<std::string> CheckPathUses(const std::vector<PathUse>& uses, bool force);

}  // namespace kinhaptics::cli
