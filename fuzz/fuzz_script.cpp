// libFuzzer target: the GUI's script parser on arbitrary bytes: steps or one std::invalid_argument naming
// the line, never a crash, a leak, a hang or another exception.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "kinhaptics/text/input_file.h"
#include "script.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace kt = kinhaptics::text;
  if (size > kt::kMaxScriptFileBytes) return -1;  // LoadScript reads no more than this
  const std::string text = kt::NormalizeInputText(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const auto steps = kinhaptics::gui::ParseScript(text, "fuzz.script");
    for (const auto& s : steps) {
      if (s.line < 1 || s.seconds < 0 || s.frames < 0) __builtin_trap();
    }
  } catch (const std::invalid_argument& e) {
    if (std::string(e.what()).rfind("fuzz.script:", 0) != 0) __builtin_trap();
  }
  return 0;
}
