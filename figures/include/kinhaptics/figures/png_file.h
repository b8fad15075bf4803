#pragma once
// A PNG written to a file with every error seen (stb's own file writer ignored a failed write or close, so
// that a full disk would pass for success). Rows Up-filtered, deflated by libdeflate (png_file.cpp).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace kinhaptics::figures {

/// Encodes width x height RGB pixels (3 bytes each, rows top first) and writes them to path. Returns
/// "PATH: cannot write the PNG: REASON" on failure.
std::optional<std::string> WritePngFile(const std::string& path, int width, int height, const std::uint8_t* rgb);

/// Encodes width x height RGB pixels (rows top first) as PNG into png; the reason on failure.
std::optional<std::string> EncodePng(int width, int height, const std::uint8_t* rgb, std::string* png);
/// The same from 32-bit pixels 0x00RRGGBB in native byte order (Cairo's RGB24), rows `stride` bytes apart.
std::optional<std::string> EncodePngXrgb(int width, int height, const std::uint8_t* xrgb, std::size_t stride,
                                         std::string* png);

/// Writes bytes to path, every write and the close checked. Returns "PATH: cannot write the WHAT: REASON".
std::optional<std::string> WriteFileChecked(const std::string& path, const std::string& bytes, const std::string& what);

}  // namespace kinhaptics::figures
