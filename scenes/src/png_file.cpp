#include "kinhaptics/scenes/png_file.h"

#include <stb_image_write.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace kinhaptics::scenes {
namespace {

void Append(void* context, void* data, int size) {
  auto* out = static_cast<std::vector<unsigned char>*>(context);
  const auto* bytes = static_cast<const unsigned char*>(data);
  out->insert(out->end(), bytes, bytes + size);
}

}  // namespace

std::optional<std::string> WritePngFile(const std::string& path, int width, int height, const std::uint8_t* rgb) {
  if (width <= 0 || height <= 0 || rgb == nullptr) return path + ": cannot write the PNG: empty image";
  std::vector<unsigned char> png;
  if (stbi_write_png_to_func(&Append, &png, width, height, 3, rgb, width * 3) == 0 || png.empty()) {
    return path + ": cannot write the PNG: encoding failed";
  }
  return WriteFileChecked(path, std::string(png.begin(), png.end()), "PNG");
}

std::optional<std::string> WriteFileChecked(const std::string& path, const std::string& bytes, const std::string& what) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) return path + ": cannot write the " + what + ": " + std::strerror(errno);
  const bool written = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;  // a full disk may only show here, when the buffer is flushed
  const int close_errno = errno;
  if (!written || !closed) {
    return path + ": cannot write the " + what + ": " + std::strerror(written ? close_errno : write_errno);
  }
  return std::nullopt;
}

}  // namespace kinhaptics::scenes
