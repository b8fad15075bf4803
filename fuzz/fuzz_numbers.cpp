// libFuzzer target: the CLI's number parsing (ParseNumberText, ParseDoubleList) on arbitrary bytes. A number
// that is accepted is finite and normal (or zero); a refusal is one CLI::ValidationError naming the flag.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "cli_verbs.h"
#include "kinhaptics/text/number_text.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace kt = kinhaptics::text;
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string why;
  if (const auto v = kt::ParseNumberText(text, &why)) {
    if (!std::isfinite(*v) || (*v != 0.0 && !std::isnormal(*v))) __builtin_trap();
  } else if (why.empty() || why.find('\n') != std::string::npos) {
    __builtin_trap();
  }
  for (std::size_t n : {std::size_t{2}, std::size_t{5}}) {
    try {
      const auto list = kinhaptics::cli::ParseDoubleList(text, n, "--lengths");
      if (list.size() != n) __builtin_trap();
      for (double x : list) {
        if (!std::isfinite(x)) __builtin_trap();
      }
    } catch (const CLI::ValidationError& e) {
      if (std::string(e.what()).find("--lengths") == std::string::npos) __builtin_trap();
    }
  }
  return 0;
}
