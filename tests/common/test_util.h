#pragma once
// Helpers shared by the tests: running the headless binary, temporary files, scene lists.
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace kinhaptics::test {

struct Process {
  int exit_code = -1;
  std::string out;  ///< stdout and stderr, or only one of them (see Run)
};

/// Runs the headless binary with args (already shell-quoted); captures stderr when stderr_only, else stdout.
/// within_s > 0: killed after that many seconds (exit code 124), for inputs that once made it hang.
inline Process RunHeadless(const std::string& args, bool stderr_only, int within_s = 0) {
  const std::string limit = within_s > 0 ? "timeout -s KILL " + std::to_string(within_s) + " " : std::string();
  const std::string cmd =
      limit + "'" + KINHAPTICS_HEADLESS_BIN + "' " + args + (stderr_only ? " 2>&1 1>/dev/null" : " 2>/dev/null");
  Process p;
  FILE* f = popen(cmd.c_str(), "r");
  if (f == nullptr) return p;
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), f)) > 0) p.out.append(buf.data(), n);
  const int status = pclose(f);
  p.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return p;
}

/// A fresh path under the system temp dir, removed when the object dies.
class TempPath {
 public:
  explicit TempPath(const std::string& name) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("kinhaptics_scenes_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + name);
    std::filesystem::remove(path_);
  }
  ~TempPath() { std::filesystem::remove(path_); }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
}

/// Every scene file shipped in scenes/ (default.toml and the lessons), sorted.
inline std::vector<std::string> ShippedScenes() {
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(KINHAPTICS_SCENES_SOURCE_DIR)) {
    if (e.path().extension() == ".toml") files.push_back(e.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace kinhaptics::test
