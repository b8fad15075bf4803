// libFuzzer target: the scene loader (toml++ and every check after it) on arbitrary bytes. It must return a
// Scene or a one-line ParseError, never crash, leak, hang or throw.
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>

#include "kinhaptics/scenes/scene.h"
#include "kinhaptics/text/input_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace kt = kinhaptics::text;
  namespace ks = kinhaptics::scenes;
  if (size > kt::kMaxSceneFileBytes) return -1;  // LoadScene reads no more than this
  const std::string text = kt::NormalizeInputText(std::string(reinterpret_cast<const char*>(data), size));
  const ks::SceneResult r = ks::ParseScene(text, "fuzz.toml");
  if (const auto* e = std::get_if<ks::ParseError>(&r)) {
    const std::string line = e->ToString();
    if (line.find('\n') != std::string::npos || line.rfind("fuzz.toml:", 0) != 0) __builtin_trap();
  }
  return 0;
}
