#include "kinhaptics/scenes/png_file.h"

#include <zlib.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace kinhaptics::scenes {
namespace {

void Put32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xff));
}

// One chunk: length, type, data, CRC of type and data.
void Chunk(std::string& out, const char* type, const unsigned char* data, std::size_t size) {
  Put32(out, static_cast<std::uint32_t>(size));
  const std::size_t type_at = out.size();
  out.append(type, 4);
  out.append(reinterpret_cast<const char*>(data), size);
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(out.data() + type_at), static_cast<uInt>(size + 4));
  Put32(out, static_cast<std::uint32_t>(crc));
}

}  // namespace

std::optional<std::string> EncodePng(int width, int height, const std::uint8_t* rgb, std::string* png) {
  if (width <= 0 || height <= 0 || rgb == nullptr) return std::string("empty image");
  const std::size_t row = static_cast<std::size_t>(width) * 3;
  std::vector<std::uint8_t> raw((row + 1) * static_cast<std::size_t>(height));
  for (int y = 0; y < height; ++y) {
    std::uint8_t* dst = raw.data() + static_cast<std::size_t>(y) * (row + 1);
    dst[0] = 0;
    std::memcpy(dst + 1, rgb + static_cast<std::size_t>(y) * row, row);
  }
  return EncodePngRows(width, height, raw, png);
}

std::optional<std::string> EncodePngRows(int width, int height, const std::vector<std::uint8_t>& raw, std::string* png) {
  if (width <= 0 || height <= 0 || raw.size() != (static_cast<std::size_t>(width) * 3 + 1) * height) {
    return std::string("empty image");
  }
  // Rows with filter 0 (none) and zlib at level 1: on figures and screenshots (flat colours, text) filters
  // gain little, and level 1 encodes several times faster than stb's encoder (BENCHMARKS.md).
  uLongf packed_size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<unsigned char> packed(packed_size);
  if (compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 1) != Z_OK) {
    return std::string("encoding failed");
  }
  png->clear();
  png->append("\x89PNG\r\n\x1a\n", 8);
  unsigned char ihdr[13] = {0, 0, 0, 0, 0, 0, 0, 0, 8, 2, 0, 0, 0};  // 8 bits, RGB, deflate, no interlace
  for (int k = 0; k < 4; ++k) {
    ihdr[k] = static_cast<unsigned char>((static_cast<std::uint32_t>(width) >> (24 - 8 * k)) & 0xff);
    ihdr[4 + k] = static_cast<unsigned char>((static_cast<std::uint32_t>(height) >> (24 - 8 * k)) & 0xff);
  }
  Chunk(*png, "IHDR", ihdr, sizeof(ihdr));
  Chunk(*png, "IDAT", packed.data(), packed_size);
  Chunk(*png, "IEND", nullptr, 0);
  return std::nullopt;
}

std::optional<std::string> WritePngFile(const std::string& path, int width, int height, const std::uint8_t* rgb) {
  std::string png;
  if (auto e = EncodePng(width, height, rgb, &png)) return path + ": cannot write the PNG: " + *e;
  return WriteFileChecked(path, png, "PNG");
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
