// The input-reading helper: regular files only, a size cap, no blocking open, BOM and CRLF.
#include "kinhaptics/text/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

namespace kinhaptics::text {
namespace {

std::string KindOf(mode_t mode) {
  if (S_ISREG(mode)) return {};
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO (named pipe)";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "an unusual kind of file";
}

std::string Bytes(std::size_t n) {
  if (n >= (std::size_t{1} << 20) && n % (std::size_t{1} << 20) == 0) return std::to_string(n >> 20) + " MiB";
  return std::to_string(n) + " bytes";
}

}  // namespace

std::string SpecialFileKind(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return {};
  return KindOf(st.st_mode);
}

std::string NormalizeInputText(std::string text) {
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  std::size_t out = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') continue;
    text[out++] = text[i];
  }
  text.resize(out);
  return text;
}

std::optional<std::string> ReadInputFile(const std::string& path, const std::string& what, std::size_t max_bytes,
                                         std::string* text) {
  text->clear();
  if (path.empty()) return "expected a " + what + " path, got ''";
  // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer. Regular files ignore it.
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return std::string("cannot be opened: ") + std::strerror(errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    return std::string("cannot be read: ") + std::strerror(err);
  }
  const std::string kind = KindOf(st.st_mode);
  if (!kind.empty()) {
    ::close(fd);
    return "is " + kind + ", not a " + what;
  }
  const auto too_large = [&](const std::string& detail) {
    return "is larger than the " + Bytes(max_bytes) + " cap on a " + what + detail;
  };
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    ::close(fd);
    return too_large(" (got " + std::to_string(st.st_size) + " bytes)");
  }
  // Read to the end but never past the cap (a file may grow while it is read, /proc files say size 0).
  std::string data(max_bytes < 65536 ? max_bytes + 1 : static_cast<std::size_t>(st.st_size) + 1, '\0');
  std::size_t used = 0;
  while (true) {
    if (used == data.size()) {
      if (data.size() > max_bytes) break;
      data.resize(std::min(max_bytes + 1, data.size() * 2 + 4096));
    }
    const ssize_t n = ::read(fd, data.data() + used, data.size() - used);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      return std::string("cannot be read: ") + std::strerror(err);
    }
    if (n == 0) break;
    used += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (used > max_bytes) return too_large("");
  data.resize(used);
  *text = NormalizeInputText(std::move(data));
  return std::nullopt;
}

}  // namespace kinhaptics::text
