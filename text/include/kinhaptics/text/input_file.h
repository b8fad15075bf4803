#pragma once
/// The one way kinhaptics reads an input file (scene, results, GUI script, a script's `load`): only a regular
/// file, never more than a stated cap, without blocking on a FIFO or a device, a UTF-8 BOM dropped and CRLF
/// line ends read as LF. The next input surface gets the same checks by calling ReadInputFile.

#include <cstddef>
#include <optional>
#include <string>

namespace kinhaptics::text {

/// Caps on what is read of each kind of input [bytes]; a larger file is refused before parsing.
inline constexpr std::size_t kMaxSceneFileBytes = std::size_t{1} << 20;     ///< 1 MiB (default.toml is ~5 KiB)
inline constexpr std::size_t kMaxScriptFileBytes = std::size_t{1} << 20;    ///< 1 MiB
inline constexpr std::size_t kMaxResultsFileBytes = std::size_t{64} << 20;  ///< 64 MiB, ~400 000 trials

/// What a path names, for messages: "a folder", "a FIFO", "a character device", ...; empty for a regular file
/// or a path that does not exist. Never opens the path, so never blocks.
std::string SpecialFileKind(const std::string& path);

/// Reads the whole regular file at path into *text (BOM dropped, CRLF -> LF). On failure returns the reason,
/// for the caller to put after "PATH: " (what is e.g. "scene file"): "expected a scene file path, got ''",
/// "is a FIFO (named pipe), not a scene file" (any non-regular file, opened without blocking), "is larger than
/// the 1 MiB cap on a scene file (got N bytes)", "cannot be opened: <strerror>", "cannot be read: <strerror>".
/// *text is left empty on failure.
std::optional<std::string> ReadInputFile(const std::string& path, const std::string& what, std::size_t max_bytes,
                                         std::string* text);

/// text without a leading UTF-8 byte-order mark and with every CRLF turned into LF (what ReadInputFile applies).
std::string NormalizeInputText(std::string text);

}  // namespace kinhaptics::text
