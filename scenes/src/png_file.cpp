#include "kinhaptics/scenes/png_file.h"

#include <zlib.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <queue>
#include <utility>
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
  if (size > 0) out.append(reinterpret_cast<const char*>(data), size);
  const uLong crc = crc32(0L, reinterpret_cast<const Bytef*>(out.data() + type_at), static_cast<uInt>(size + 4));
  Put32(out, static_cast<std::uint32_t>(crc));
}

// --- A deflate encoder for PNG scanlines (RFC 1950 / 1951) -------------------------------------------------
// Figures are flat grounds, anti-aliased text and lines, and smoothly shaded maps. Every row but the first is
// Up-filtered (the difference to the row above: zero on grounds and vertical edges, small on shading) and
// coded as one dynamic-Huffman block of literals and runs that repeat the pixel before (distance 3). The
// Huffman code comes from the rows' statistics (every 16th row, each symbol counted at least once so that
// every symbol has a code). This is several times faster than zlib's deflate at level 1 on such pictures and
// gives files of about the same size (BENCHMARKS.md, issue 15).

// Length codes 257..285 for run lengths 3..258: base length and extra bits (RFC 1951 3.2.5).
constexpr std::array<int, 29> kLenBase = {3,  4,  5,  6,  7,  8,  9,  10, 11,  13,  15,  17,  19,  23, 27,
                                          31, 35, 43, 51, 59, 67, 83, 99, 115, 131, 163, 195, 227, 258};
constexpr std::array<int, 29> kLenExtra = {0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2,
                                           2, 3, 3, 3, 3, 4, 4, 4, 4, 5, 5, 5, 5, 0};
constexpr int kLitLenSymbols = 286;
constexpr int kEndOfBlock = 256;
constexpr std::size_t kRunDistance = 3;  // one RGB pixel back
constexpr int kHistogramRowStep = 16;
static_assert(std::endian::native == std::endian::little, "RunLength and the xRGB rows read words little-endian");

struct LengthCode {
  std::uint16_t symbol = 0;
  std::uint8_t extra_bits = 0;
  std::uint16_t extra = 0;
};

const std::array<LengthCode, 259>& LengthCodes() {
  static const std::array<LengthCode, 259> table = [] {
    std::array<LengthCode, 259> t{};
    for (int c = 0; c < 29; ++c) {
      const int end = c + 1 < 29 ? kLenBase[static_cast<std::size_t>(c) + 1] : 259;
      for (int l = kLenBase[static_cast<std::size_t>(c)]; l < end; ++l) {
        t[static_cast<std::size_t>(l)] = {static_cast<std::uint16_t>(257 + c),
                                          static_cast<std::uint8_t>(kLenExtra[static_cast<std::size_t>(c)]),
                                          static_cast<std::uint16_t>(l - kLenBase[static_cast<std::size_t>(c)])};
      }
    }
    t[258] = {285, 0, 0};  // 258 has a code of its own, not 227 + 31
    return t;
  }();
  return table;
}

// Huffman code lengths for the frequencies, none longer than max_bits (the frequencies are halved until the
// tree is shallow enough). Symbols of frequency 0 get length 0; a single used symbol gets length 1.
std::vector<std::uint8_t> HuffmanLengths(std::vector<std::uint64_t> freq, int max_bits) {
  const std::size_t n = freq.size();
  std::vector<std::uint8_t> lengths(n, 0);
  for (;;) {
    std::vector<std::size_t> used;
    for (std::size_t s = 0; s < n; ++s) {
      if (freq[s] > 0) used.push_back(s);
    }
    if (used.empty()) return lengths;
    if (used.size() == 1) {
      lengths[used[0]] = 1;
      return lengths;
    }
    const std::size_t m = used.size();
    std::vector<std::size_t> parent(2 * m - 1, 0);
    using Node = std::pair<std::uint64_t, std::size_t>;  // weight, node (leaves 0..m-1, then the merged)
    std::priority_queue<Node, std::vector<Node>, std::greater<Node>> queue;
    for (std::size_t i = 0; i < m; ++i) queue.push({freq[used[i]], i});
    std::size_t next = m;
    while (queue.size() > 1) {
      const Node a = queue.top();
      queue.pop();
      const Node b = queue.top();
      queue.pop();
      parent[a.second] = parent[b.second] = next;
      queue.push({a.first + b.first, next++});
    }
    std::vector<int> depth(2 * m - 1, 0);  // the root is node 2m - 2; parents have higher numbers
    int deepest = 0;
    for (std::size_t i = 2 * m - 1; i-- > 0;) {
      if (i != 2 * m - 2) depth[i] = depth[parent[i]] + 1;
      if (i < m) deepest = std::max(deepest, depth[i]);
    }
    if (deepest <= max_bits) {
      for (std::size_t i = 0; i < m; ++i) lengths[used[i]] = static_cast<std::uint8_t>(depth[i]);
      return lengths;
    }
    for (auto& f : freq) f = f > 0 ? (f + 1) / 2 : 0;
  }
}

// Canonical codes of the lengths (RFC 1951 3.2.2), bit-reversed for deflate's least-significant-first stream.
std::vector<std::uint16_t> CanonicalCodes(const std::vector<std::uint8_t>& lengths) {
  std::array<int, 16> count{};
  for (const auto l : lengths) ++count[l];
  count[0] = 0;
  std::array<int, 16> next{};
  int code = 0;
  for (std::size_t b = 1; b < 16; ++b) {
    code = (code + count[b - 1]) << 1;
    next[b] = code;
  }
  std::vector<std::uint16_t> codes(lengths.size(), 0);
  for (std::size_t s = 0; s < lengths.size(); ++s) {
    if (lengths[s] == 0) continue;
    int c = next[lengths[s]]++;
    int reversed = 0;
    for (int b = 0; b < lengths[s]; ++b) {
      reversed = (reversed << 1) | (c & 1);
      c >>= 1;
    }
    codes[s] = static_cast<std::uint16_t>(reversed);
  }
  return codes;
}

// Bits packed least significant first into a buffer large enough for them and 8 bytes more: each Put
// stores the whole accumulator and moves on by the bytes completed (no branch on the bit count).
class BitWriter {
 public:
  explicit BitWriter(std::uint8_t* out) : p_(out) {}
  void Put(std::uint32_t value, int bits) {  // bits <= 32
    acc_ |= static_cast<std::uint64_t>(value) << count_;
    count_ += bits;
    std::memcpy(p_, &acc_, 8);  // little-endian: the completed bytes first
    p_ += count_ >> 3;
    acc_ >>= count_ & ~7;
    count_ &= 7;
  }
  // Pads to a whole byte; returns the end of the bytes written.
  std::uint8_t* Finish() {
    if (count_ > 0) *p_++ = static_cast<std::uint8_t>(acc_);
    count_ = 0;
    acc_ = 0;
    return p_;
  }

 private:
  std::uint8_t* p_;
  std::uint64_t acc_ = 0;  // fewer than 8 bits between calls
  int count_ = 0;
};

// Adler-32 (RFC 1950) of n more bytes, a and b below 65521 on entry and exit. With SSE2 16 bytes at a time:
// over a block of k bytes a grows by their sum and b by k * a + sum (k - i) x_i, the weights 16..1 within
// each 16 bytes (madd) plus 16 times the sums of the 16-byte groups before (vps); k <= 4096 keeps each lane
// below 2^32. Several times faster than zlib's adler32 on rows.
void Adler32Update(std::uint32_t* a, std::uint32_t* b, const std::uint8_t* p, std::size_t n) {
  constexpr std::uint32_t kMod = 65521;
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  const __m128i w_lo = _mm_setr_epi16(16, 15, 14, 13, 12, 11, 10, 9), w_hi = _mm_setr_epi16(8, 7, 6, 5, 4, 3, 2, 1);
  while (n >= 16) {
    const std::size_t k = std::min<std::size_t>(n, 4096) & ~std::size_t{15};
    __m128i vs1 = zero, vs2 = zero, vps = zero;
    for (std::size_t i = 0; i < k; i += 16) {
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + i));
      vps = _mm_add_epi32(vps, vs1);
      vs1 = _mm_add_epi32(vs1, _mm_sad_epu8(x, zero));
      vs2 = _mm_add_epi32(vs2, _mm_madd_epi16(_mm_unpacklo_epi8(x, zero), w_lo));
      vs2 = _mm_add_epi32(vs2, _mm_madd_epi16(_mm_unpackhi_epi8(x, zero), w_hi));
    }
    vs2 = _mm_add_epi32(vs2, _mm_slli_epi32(vps, 4));
    alignas(16) std::uint32_t l1[4], l2[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(l1), vs1);
    _mm_store_si128(reinterpret_cast<__m128i*>(l2), vs2);
    const std::uint64_t s1 = std::uint64_t{l1[0]} + l1[2], s2 = std::uint64_t{l2[0]} + l2[1] + l2[2] + l2[3];
    *b = static_cast<std::uint32_t>((*b + static_cast<std::uint64_t>(k) * *a + s2) % kMod);
    *a = static_cast<std::uint32_t>((*a + s1) % kMod);
    p += k;
    n -= k;
  }
#endif
  while (n > 0) {
    const std::size_t k = std::min<std::size_t>(n, 4096);
    for (std::size_t i = 0; i < k; ++i) {
      *a += p[i];
      *b += *a;
      if ((i & 255) == 255) *b %= kMod;  // a < 2^20 here; b stays below 2^32
    }
    *a %= kMod;
    *b %= kMod;
    p += k;
    n -= k;
  }
}

// How many bytes from b on (at most `longest`) equal the bytes kRunDistance before them, 8 at a time.
inline std::size_t RunLength(const std::uint8_t* b, std::size_t longest) {
  std::size_t length = 0;
  while (length + 8 <= longest) {
    std::uint64_t here = 0, back = 0;
    std::memcpy(&here, b + length, 8);
    std::memcpy(&back, b + length - kRunDistance, 8);
    const std::uint64_t diff = here ^ back;
    if (diff != 0) {
      // The first differing byte in memory order (the bytes above were read little-endian on x86 / ARM).
      return length + static_cast<std::size_t>(__builtin_ctzll(diff) / 8);
    }
    length += 8;
  }
  while (length < longest && b[length] == b[length - kRunDistance]) ++length;
  return length;
}

// Calls literal(byte) and run(length) over one filtered scanline: a run repeats the bytes kRunDistance back.
template <class Literal, class Run>
void Tokenize(const std::uint8_t* b, std::size_t n, Literal literal, Run run) {
  std::size_t p = 0;
  for (; p < n && p < kRunDistance; ++p) literal(b[p]);
  while (p < n) {
    const std::size_t length = RunLength(b + p, std::min<std::size_t>(258, n - p));
    if (length >= 3) {
      run(length);
      p += length;
    } else {
      literal(b[p++]);
    }
  }
}

// The zlib stream of a width x height RGB image whose row y (RGB, width * 3 bytes) row(y, dst) writes (it may
// write one byte more).
template <class Row>
void DeflateScanlines(int width, int height, const Row& row, std::string* out) {
  const std::size_t row_bytes = static_cast<std::size_t>(width) * 3, line = row_bytes + 1;
  std::vector<std::uint8_t> cur(row_bytes + 1), prev(row_bytes + 1), filtered(line);
  // The filtered scanline of row y into `filtered`, from row y in cur and row y - 1 in prev.
  auto filter = [&](int y) {
    if (y == 0) {
      filtered[0] = 0;  // none
      std::memcpy(filtered.data() + 1, cur.data(), row_bytes);
    } else {
      filtered[0] = 2;  // up
      for (std::size_t i = 0; i < row_bytes; ++i) filtered[i + 1] = static_cast<std::uint8_t>(cur[i] - prev[i]);
    }
  };
  const auto& lengths_of = LengthCodes();

  std::vector<std::uint64_t> freq(kLitLenSymbols, 1);  // every symbol gets a code: the sample may miss some
  for (int y = 0; y < height; y += kHistogramRowStep) {
    if (y > 0) row(y - 1, prev.data());
    row(y, cur.data());
    filter(y);
    Tokenize(filtered.data(), line, [&](std::uint8_t c) { ++freq[c]; },
             [&](std::size_t l) { ++freq[lengths_of[l].symbol]; });
  }
  const std::vector<std::uint8_t> lit_len = HuffmanLengths(freq, 15);
  const std::vector<std::uint8_t> dist_len = {0, 0, 1, 1};  // distance 3 is code 2; code 3 completes the tree
  std::vector<std::uint64_t> cl_freq(19, 0);
  for (const auto l : lit_len) ++cl_freq[l];
  for (const auto l : dist_len) ++cl_freq[l];
  const std::vector<std::uint8_t> cl_len = HuffmanLengths(cl_freq, 7);
  static constexpr std::array<int, 19> kOrder = {16, 17, 18, 0, 8, 7, 9, 6, 10, 5, 11, 4, 12, 3, 13, 2, 14, 1, 15};
  const std::vector<std::uint16_t> lit_code = CanonicalCodes(lit_len), dist_code = CanonicalCodes(dist_len),
                                   cl_code = CanonicalCodes(cl_len);

  // At most 15 + 5 + 1 bits per run of 3 bytes or 15 bits per literal byte, plus the header and the 8 bytes
  // BitWriter stores past the end.
  const std::size_t bound = (line * static_cast<std::size_t>(height)) * 2 + 1024;
  std::unique_ptr<std::uint8_t[]> buffer(new std::uint8_t[bound]);
  BitWriter bits(buffer.get());
  bits.Put(1, 1);  // the final block
  bits.Put(2, 2);  // dynamic Huffman codes
  bits.Put(static_cast<std::uint32_t>(kLitLenSymbols - 257), 5);
  bits.Put(static_cast<std::uint32_t>(dist_len.size() - 1), 5);
  bits.Put(19 - 4, 4);
  for (const int s : kOrder) bits.Put(cl_len[static_cast<std::size_t>(s)], 3);
  for (const auto l : lit_len) bits.Put(cl_code[l], cl_len[l]);
  for (const auto l : dist_len) bits.Put(cl_code[l], cl_len[l]);
  // Each run's symbol, extra bits and distance code as one bit string.
  std::array<std::uint32_t, 259> run_code{};
  std::array<std::uint8_t, 259> run_bits{};
  for (std::size_t l = 3; l <= 258; ++l) {
    const LengthCode& lc = lengths_of[l];
    const int len = lit_len[lc.symbol];
    run_code[l] = lit_code[lc.symbol] | (std::uint32_t{lc.extra} << len) |
                  (std::uint32_t{dist_code[2]} << (len + lc.extra_bits));
    run_bits[l] = static_cast<std::uint8_t>(len + lc.extra_bits + dist_len[2]);  // at most 15 + 5 + 1
  }
  std::uint32_t adler_a = 1, adler_b = 0;
  for (int y = 0; y < height; ++y) {
    row(y, cur.data());
    filter(y);
    std::swap(cur, prev);
    Adler32Update(&adler_a, &adler_b, filtered.data(), line);
    Tokenize(
        filtered.data(), line, [&](std::uint8_t c) { bits.Put(lit_code[c], lit_len[c]); },
        [&](std::size_t l) { bits.Put(run_code[l], run_bits[l]); });
  }
  bits.Put(lit_code[kEndOfBlock], lit_len[kEndOfBlock]);
  const std::uint8_t* end = bits.Finish();
  out->push_back(0x78);  // deflate, 32 KiB window
  out->push_back(0x01);  // fastest; (0x78 * 256 + 0x01) % 31 == 0
  out->append(reinterpret_cast<const char*>(buffer.get()), static_cast<std::size_t>(end - buffer.get()));
  Put32(*out, (adler_b << 16) | adler_a);
}

template <class Row>
std::optional<std::string> Encode(int width, int height, const Row& row, std::string* png) {
  if (width <= 0 || height <= 0) return std::string("empty image");
  std::string idat;
  DeflateScanlines(width, height, row, &idat);
  png->clear();
  png->append("\x89PNG\r\n\x1a\n", 8);
  unsigned char ihdr[13] = {0, 0, 0, 0, 0, 0, 0, 0, 8, 2, 0, 0, 0};  // 8 bits, RGB, deflate, no interlace
  for (int k = 0; k < 4; ++k) {
    ihdr[k] = static_cast<unsigned char>((static_cast<std::uint32_t>(width) >> (24 - 8 * k)) & 0xff);
    ihdr[4 + k] = static_cast<unsigned char>((static_cast<std::uint32_t>(height) >> (24 - 8 * k)) & 0xff);
  }
  Chunk(*png, "IHDR", ihdr, sizeof(ihdr));
  Chunk(*png, "IDAT", reinterpret_cast<const unsigned char*>(idat.data()), idat.size());
  Chunk(*png, "IEND", nullptr, 0);
  return std::nullopt;
}

}  // namespace

std::optional<std::string> EncodePng(int width, int height, const std::uint8_t* rgb, std::string* png) {
  if (width <= 0 || height <= 0 || rgb == nullptr) return std::string("empty image");
  const std::size_t row_bytes = static_cast<std::size_t>(width) * 3;
  return Encode(
      width, height,
      [&](int y, std::uint8_t* dst) { std::memcpy(dst, rgb + static_cast<std::size_t>(y) * row_bytes, row_bytes); },
      png);
}

std::optional<std::string> EncodePngXrgb(int width, int height, const std::uint8_t* xrgb, std::size_t stride,
                                         std::string* png) {
  if (width <= 0 || height <= 0 || xrgb == nullptr || stride < static_cast<std::size_t>(width) * 4) {
    return std::string("empty image");
  }
  return Encode(
      width, height,
      [&](int y, std::uint8_t* dst) {
        std::uint32_t px = 0;
        const std::uint8_t* src = xrgb + static_cast<std::size_t>(y) * stride;
        for (int x = 0; x < width; ++x, src += 4, dst += 3) {
          std::memcpy(&px, src, 4);  // native-endian 0x00RRGGBB, as Cairo's RGB24 stores it
          // R, G, B, 0 in memory order on a little-endian machine: one store, the 0 overwritten next pixel
          const std::uint32_t rgb0 = __builtin_bswap32(px << 8);
          std::memcpy(dst, &rgb0, 4);
        }
      },
      png);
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
