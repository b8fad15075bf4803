#include "kinhaptics/figures/png_file.h"

#include <libdeflate.h>

#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>

#include "kinhaptics/mechanisms/cell_buffer.h"

namespace kinhaptics::figures {
namespace {

// libdeflate's level 1: figures are flat grounds, anti-aliased lines and text and smoothly shaded maps, which
// its fastest level codes to about the size of zlib's level 1 in a fraction of its time.
constexpr int kDeflateLevel = 1;

void Put32(std::string& out, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) out.push_back(static_cast<char>((v >> s) & 0xff));
}

// One chunk: length, type, data, CRC of type and data.
void Chunk(std::string& out, const char* type, const unsigned char* data, std::size_t size) {
  Put32(out, static_cast<std::uint32_t>(size));
  const std::size_t type_at = out.size();
  out.append(type, 4);
  if (size > 0) out.append(reinterpret_cast<const char*>(data), size);
  Put32(out, libdeflate_crc32(0, out.data() + type_at, size + 4));
}

struct CompressorDeleter {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

// The PNG of a width x height RGB image whose filtered scanlines filter_row(y, line) writes: line[0] is the
// filter type, then 3 * width bytes. Every row but the first is Up-filtered (the difference to the row above:
// zero on grounds and vertical edges, small on shading), which is what makes figures compress well.
template <class FilterRow>
std::optional<std::string> Encode(int width, int height, const FilterRow& filter_row, std::string* png) {
  // The scanlines and the coded stream in buffers that are written before they are read (not zeroed first).
  const std::size_t line = static_cast<std::size_t>(width) * 3 + 1, raw_size = line * static_cast<std::size_t>(height);
  // The scanlines in huge pages when large (cell_buffer.h: a 1024 x 1024 map figure's are 4 MB).
  const mechanisms::CellBuffer<std::uint8_t> raw(raw_size);
  for (int y = 0; y < height; ++y) filter_row(y, raw.data() + line * static_cast<std::size_t>(y));

  const std::unique_ptr<libdeflate_compressor, CompressorDeleter> compressor(
      libdeflate_alloc_compressor(kDeflateLevel));
  if (!compressor) return std::string("out of memory for the deflate coder");

  png->clear();
  png->append("\x89PNG\r\n\x1a\n", 8);
  unsigned char ihdr[13] = {0, 0, 0, 0, 0, 0, 0, 0, 8, 2, 0, 0, 0};  // 8 bits, RGB, deflate, no interlace
  for (int k = 0; k < 4; ++k) {
    ihdr[k] = static_cast<unsigned char>((static_cast<std::uint32_t>(width) >> (24 - 8 * k)) & 0xff);
    ihdr[4 + k] = static_cast<unsigned char>((static_cast<std::uint32_t>(height) >> (24 - 8 * k)) & 0xff);
  }
  Chunk(*png, "IHDR", ihdr, sizeof(ihdr));

  // The zlib stream of the scanlines, as one IDAT chunk.
  const std::size_t bound = libdeflate_zlib_compress_bound(compressor.get(), raw_size);
  const auto idat = std::make_unique_for_overwrite<std::uint8_t[]>(bound);
  const std::size_t size = libdeflate_zlib_compress(compressor.get(), raw.data(), raw_size, idat.get(), bound);
  if (size == 0) return std::string("the deflate coder's output exceeded its own bound");
  Chunk(*png, "IDAT", idat.get(), size);
  Chunk(*png, "IEND", nullptr, 0);
  return std::nullopt;
}

// Row of 32-bit pixels 0x00RRGGBB (native order, Cairo's RGB24) as RGB bytes at dst, minus the row above's
// bytes when above is not null. A pixel at a time as one word: R, G, B, 0 stored in one write, whose 0 the
// next pixel overwrites; the row's last pixel stores its 3 bytes alone.
void XrgbRow(const std::uint8_t* row, const std::uint8_t* above, int width, std::uint8_t* dst) {
  static_assert(std::endian::native == std::endian::little, "the pixels are read as little-endian words");
  auto pixel = [&](int x) {
    std::uint32_t px = 0, up = 0;
    std::memcpy(&px, row + 4 * static_cast<std::size_t>(x), 4);
    if (above != nullptr) {
      std::memcpy(&up, above + 4 * static_cast<std::size_t>(x), 4);
      px = ((px | 0x80808080u) - (up & 0x7f7f7f7fu)) ^ ((px ^ ~up) & 0x80808080u);  // byte-wise, no borrows
    }
    return __builtin_bswap32(px << 8);  // R, G, B, 0 in memory order
  };
  for (int x = 0; x + 1 < width; ++x) {
    const std::uint32_t rgb0 = pixel(x);
    std::memcpy(dst + 3 * static_cast<std::size_t>(x), &rgb0, 4);
  }
  const std::uint32_t last = pixel(width - 1);
  std::memcpy(dst + 3 * static_cast<std::size_t>(width - 1), &last, 3);
}

}  // namespace

std::optional<std::string> EncodePng(int width, int height, const std::uint8_t* rgb, std::string* png) {
  if (width <= 0 || height <= 0 || rgb == nullptr) return std::string("empty image");
  const std::size_t row_bytes = static_cast<std::size_t>(width) * 3;
  return Encode(
      width, height,
      [&](int y, std::uint8_t* line) {
        const std::uint8_t* row = rgb + static_cast<std::size_t>(y) * row_bytes;
        if (y == 0) {
          line[0] = 0;  // none
          std::memcpy(line + 1, row, row_bytes);
          return;
        }
        line[0] = 2;  // up
        const std::uint8_t* above = row - row_bytes;
        for (std::size_t i = 0; i < row_bytes; ++i) line[i + 1] = static_cast<std::uint8_t>(row[i] - above[i]);
      },
      png);
}

std::optional<std::string> EncodePngXrgb(int width, int height, const std::uint8_t* xrgb, std::size_t stride,
                                         std::string* png) {
  if (width <= 0 || height <= 0 || xrgb == nullptr || stride < static_cast<std::size_t>(width) * 4) {
    return std::string("empty image");
  }
  return Encode(
      width, height,
      [&](int y, std::uint8_t* line) {
        const std::uint8_t* row = xrgb + static_cast<std::size_t>(y) * stride;
        line[0] = y == 0 ? 0 : 2;  // none, then up
        XrgbRow(row, y == 0 ? nullptr : row - stride, width, line + 1);
      },
      png);
}

std::optional<std::string> WritePngFile(const std::string& path, int width, int height, const std::uint8_t* rgb) {
  std::string png;
  if (auto e = EncodePng(width, height, rgb, &png)) return path + ": cannot write the PNG: " + *e;
  return WriteFileChecked(path, png, "PNG");
}

std::optional<std::string> WriteFileChecked(const std::string& path, const std::string& bytes,
                                            const std::string& what) {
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

}  // namespace kinhaptics::figures
