// libFuzzer target: the CLI's flag parsing. The bytes, split at newlines, are the arguments of a command whose
// flags carry the verbs' own checks (flag_checks.h, ParseDoubleList) through CLI11, as `kinhaptics` parses
// them; each piece also goes to every check alone, and pairs of them to the same-file check of the outputs.
// What fails it besides a crash or a sanitizer report: a refusal that is not CLI11's ParseError, a message of a
// value without a newline that spans lines or does not quote the value as given, an accepted value outside
// its range.
#include <sys/stat.h>
#include <CLI/CLI.hpp>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "cli_verbs.h"
#include "flag_checks.h"
#include "output_paths.h"

namespace {

namespace kc = kinhaptics::cli;

void ExpectNamed(const std::string& why, const std::string& text) {
  if (why.empty() || text.find('\n') != std::string::npos) return;
  if (why.find('\n') != std::string::npos || why.find("'" + text + "'") == std::string::npos) __builtin_trap();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> args{"kinhaptics"};
  for (std::size_t start = 0; start <= raw.size() && args.size() < 64;) {
    const std::size_t nl = std::min(raw.find('\n', start), raw.size());
    args.push_back(raw.substr(start, nl - start));
    start = nl + 1;
  }
  for (std::size_t i = 1; i < args.size(); ++i) {
    const std::string& t = args[i];
    ExpectNamed(kc::SecondsCheck(t), t);
    ExpectNamed(kc::FramesCheck(t), t);
    ExpectNamed(kc::ScreenshotCheck(t), t);
    ExpectNamed(kc::SinceCheck(t), t);
    int w = 0, h = 0;
    const std::string size_why = kc::SizeCheck(t, &w, &h);
    ExpectNamed(size_why, t);
    if (size_why.empty() && (w < 64 || h < 64 || w > 3840 || h > 2160)) __builtin_trap();
    if (kc::FramesCheck(t).empty() && (std::stoi(t) < 1 || std::stoi(t) > kc::kMaxScreenshotFrames)) __builtin_trap();
  }
  // A command line of the flags, parsed as the verbs parse theirs.
  CLI::App app{"fuzz"};
  app.require_subcommand(0, 1);
  auto* run = app.add_subcommand("run");
  std::string scene, trace, json, results, since, lengths, size_text;
  double timeout = 0;
  int frames = 0;
  run->add_option("scene", scene)->check(kc::PathCheck);
  run->add_option("--trace", trace)->check(kc::PathCheck);
  run->add_option("--json", json)->check(kc::PathCheck);
  run->add_option("--results", results)->check(kc::PathCheck);
  run->add_option("--timeout", timeout)->check(kc::SecondsCheck);
  auto* gui = app.add_subcommand("gui");
  gui->add_option("--frames", frames)->check(kc::FramesCheck);
  gui->add_option("--screenshot", json)->check(kc::ScreenshotCheck);
  gui->add_option("--size", size_text);
  auto* report = app.add_subcommand("report");
  report->add_option("--since", since)->check(kc::SinceCheck);
  report->add_option("--lengths", lengths);
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), const_cast<char**>(argv.data()));
  } catch (const CLI::ParseError&) {
    return 0;  // refused as the CLI refuses: exit 2 with CLI11's line
  }
  if (run->parsed() && run->count("--timeout") > 0 && !(timeout > 0 && timeout <= kc::kMaxFlagSeconds))
    __builtin_trap();
  if (gui->parsed() && gui->count("--frames") > 0 && !(frames >= 1 && frames <= kc::kMaxScreenshotFrames))
    __builtin_trap();
  if (!lengths.empty()) {
    try {
      (void)kc::ParseDoubleList(lengths, 2, "--lengths");
    } catch (const CLI::ValidationError& e) {
      if (std::string(e.what()).find("--lengths") == std::string::npos) __builtin_trap();
    }
  }
  if (run->parsed()) {
    // The same-file check: never throws, and a path is always the same file as itself when written.
    (void)kc::CheckPathUses({{"scene", scene, kc::PathUse::kInput},
                             {"--trace", trace, kc::PathUse::kOutput},
                             {"--json", json, kc::PathUse::kOutput},
                             {"--results", results, kc::PathUse::kAppend}},
                            false);
    // A regular file, a folder or a path not yet made, named by two outputs, is always refused (devices and
    // FIFOs are not files whose content could be lost).
    struct stat st {};
    const bool file = ::stat(trace.c_str(), &st) != 0 || S_ISREG(st.st_mode) || S_ISDIR(st.st_mode);
    if (!trace.empty() && trace != "-" && trace.find('\0') == std::string::npos && file &&
        !kc::CheckPathUses({{"--trace", trace, kc::PathUse::kOutput}, {"--json", trace, kc::PathUse::kOutput}}, true)) {
      __builtin_trap();
    }
  }
  return 0;
}
