#include "kinhaptics/scenes/png_file.h"

#include <zlib.h>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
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

// The best instruction set the encoder may use (SetPngIsaForTesting lowers it).
std::atomic<PngIsa> g_isa_limit{PngIsa::kAvx2};

// Whether the encoder may use isa: the CPU has it and the limit allows it (checked once per picture).
bool Allowed(PngIsa isa) {
  if (static_cast<int>(isa) > static_cast<int>(g_isa_limit.load(std::memory_order_relaxed))) return false;
#if defined(__SSE2__)
  switch (isa) {
    case PngIsa::kSse2: return true;
    case PngIsa::kSsse3: return __builtin_cpu_supports("ssse3");
    case PngIsa::kAvx2: return __builtin_cpu_supports("avx2");
  }
#endif
  return false;
}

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

// Bits packed least significant first into a buffer that Reserve keeps large enough for them and 8 bytes
// more. Add puts bits in the accumulator, Flush stores the whole accumulator and moves on by the bytes
// completed (no branch on the bit count); between flushes at most 56 bits may be added.
class BitWriter {
 public:
  explicit BitWriter(std::size_t capacity) { Grow(capacity); }
  // Room for `bytes` more bytes (and the 8 a flush stores): the buffer grows to twice its size, or more.
  void Reserve(std::size_t bytes) {
    if (Written() + bytes + 8 > capacity_) Grow(std::max(2 * capacity_, Written() + bytes + 8));
  }
  std::size_t Written() const { return static_cast<std::size_t>(p_ - buffer_.get()); }
  const std::uint8_t* data() const { return buffer_.get(); }
  void Add(std::uint32_t value, int bits) {
    acc_ |= static_cast<std::uint64_t>(value) << count_;
    count_ += bits;
  }
  void Flush() {
    std::memcpy(p_, &acc_, 8);  // little-endian: the completed bytes first
    p_ += count_ >> 3;
    acc_ >>= count_ & ~7;
    count_ &= 7;
  }
  void Put(std::uint32_t value, int bits) {  // bits <= 32
    Add(value, bits);
    Flush();
  }
  // Pads to a whole byte.
  void Finish() {
    if (count_ > 0) *p_++ = static_cast<std::uint8_t>(acc_);
    count_ = 0;
    acc_ = 0;
  }

 private:
  void Grow(std::size_t capacity) {
    std::unique_ptr<std::uint8_t[]> grown(new std::uint8_t[capacity]);  // not value-initialized: written next
    const std::size_t written = buffer_ ? Written() : 0;
    if (written > 0) std::memcpy(grown.get(), buffer_.get(), written);
    buffer_ = std::move(grown);
    capacity_ = capacity;
    p_ = buffer_.get() + written;
  }

  std::unique_ptr<std::uint8_t[]> buffer_;
  std::size_t capacity_ = 0;
  std::uint8_t* p_ = nullptr;
  std::uint64_t acc_ = 0;  // fewer than 8 bits after a flush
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

#if defined(__SSE2__)
// The same with AVX2, 32 bytes at a time: the weights 32..1 by one multiply-add of bytes, then of pairs.
__attribute__((target("avx2"))) void Adler32UpdateAvx2(std::uint32_t* a, std::uint32_t* b, const std::uint8_t* p,
                                                       std::size_t n) {
  constexpr std::uint32_t kMod = 65521;
  const __m256i zero = _mm256_setzero_si256(), ones = _mm256_set1_epi16(1);
  const __m256i weights = _mm256_setr_epi8(32, 31, 30, 29, 28, 27, 26, 25, 24, 23, 22, 21, 20, 19, 18, 17, 16, 15,
                                           14, 13, 12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1);
  while (n >= 32) {
    const std::size_t k = std::min<std::size_t>(n, 4096) & ~std::size_t{31};
    __m256i vs1 = zero, vs2 = zero, vps = zero;
    for (std::size_t i = 0; i < k; i += 32) {
      const __m256i x = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p + i));
      vps = _mm256_add_epi32(vps, vs1);
      vs1 = _mm256_add_epi32(vs1, _mm256_sad_epu8(x, zero));
      vs2 = _mm256_add_epi32(vs2, _mm256_madd_epi16(_mm256_maddubs_epi16(x, weights), ones));  // pairs <= 16065
    }
    vs2 = _mm256_add_epi32(vs2, _mm256_slli_epi32(vps, 5));
    alignas(32) std::uint32_t l1[8], l2[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(l1), vs1);
    _mm256_store_si256(reinterpret_cast<__m256i*>(l2), vs2);
    std::uint64_t s1 = 0, s2 = 0;
    for (int j = 0; j < 8; ++j) {
      s1 += l1[j];
      s2 += l2[j];
    }
    *b = static_cast<std::uint32_t>((*b + static_cast<std::uint64_t>(k) * *a + s2) % kMod);
    *a = static_cast<std::uint32_t>((*a + s1) % kMod);
    p += k;
    n -= k;
  }
  // Clean upper halves for the SSE code that follows (GCC inserts no vzeroupper for a target attribute):
  // dirty, they slow every SSE instruction after.
  _mm256_zeroupper();
  Adler32Update(a, b, p, n);
}
#endif

// One filtered scanline (the filter byte, then the row's bytes) with room around it: kLineFront bytes before
// (the comparisons with the bytes kRunDistance back start at the line's first byte) and kLineBack after
// (EqualBits reads whole 64-byte words, the row filters store 16 bytes at a time).
constexpr std::size_t kLineFront = 16, kLineBack = 80;

// Bit p of eq: line[p] == line[p - kRunDistance] (0 for p < kRunDistance and for p >= n), in
// words = ceil(n / 64) words and one more, 0, that ends every scan.
void EqualBits(const std::uint8_t* line, std::size_t n, std::size_t words, std::uint64_t* eq) {
  for (std::size_t w = 0; w < words; ++w) {
    const std::uint8_t* s = line + w * 64;
    std::uint64_t m = 0;
#if defined(__SSE2__)
    for (int k = 0; k < 4; ++k) {
      const __m128i here = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + 16 * k));
      const __m128i back = _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + 16 * k - kRunDistance));
      m |= std::uint64_t{static_cast<std::uint16_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(here, back)))} << (16 * k);
    }
#else
    for (int k = 0; k < 64; ++k) m |= std::uint64_t{s[k] == s[k - static_cast<int>(kRunDistance)]} << k;
#endif
    eq[w] = m;
  }
  eq[0] &= ~std::uint64_t{(1u << kRunDistance) - 1};
  if (n % 64 != 0) eq[words - 1] &= (std::uint64_t{1} << (n % 64)) - 1;
  eq[words] = 0;
}

#if defined(__SSE2__)
// The same with AVX2, two compares per word.
__attribute__((target("avx2"))) void EqualBitsAvx2(const std::uint8_t* line, std::size_t n, std::size_t words,
                                                   std::uint64_t* eq) {
  for (std::size_t w = 0; w < words; ++w) {
    const std::uint8_t* s = line + w * 64;
    std::uint64_t m = 0;
    for (int k = 0; k < 2; ++k) {
      const __m256i here = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + 32 * k));
      const __m256i back = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(s + 32 * k - kRunDistance));
      m |= std::uint64_t{static_cast<std::uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(here, back)))} << (32 * k);
    }
    eq[w] = m;
  }
  _mm256_zeroupper();  // see Adler32UpdateAvx2
  eq[0] &= ~std::uint64_t{(1u << kRunDistance) - 1};
  if (n % 64 != 0) eq[words - 1] &= (std::uint64_t{1} << (n % 64)) - 1;
  eq[words] = 0;
}
#endif

// The runs of a scanline as bit masks: a run is a stretch of at least 3 set eq bits (bytes that equal the
// bytes kRunDistance back), taken whole; bit p of begin is set where one begins, of end where one ends (its
// last byte). Both masks come from word operations alone, so that the tokens can then be read off them
// without a chain of dependent steps from one token to the next.
void RunBounds(const std::uint64_t* eq, std::size_t words, std::uint64_t* begin, std::uint64_t* end) {
  // starts(w): where at least 3 set bits start; c: the bits of such stretches (each start and the two after
  // it, carried over from the word before).
  auto starts = [&](std::size_t w) {
    const std::uint64_t e = eq[w], next = eq[w + 1];
    return e & ((e >> 1) | (next << 63)) & ((e >> 2) | (next << 62));
  };
  std::uint64_t s = words > 0 ? starts(0) : 0;
  std::uint64_t c_before = 0, c = s | (s << 1) | (s << 2);
  for (std::size_t w = 0; w < words; ++w) {
    const std::uint64_t s_next = w + 1 < words ? starts(w + 1) : 0;
    const std::uint64_t c_next = s_next | (s_next << 1) | (s >> 63) | (s_next << 2) | (s >> 62);
    begin[w] = c & ~((c << 1) | (c_before >> 63));
    end[w] = c & ~((c >> 1) | (c_next << 63));
    s = s_next;
    c_before = c;
    c = c_next;
  }
  end[words] = 0;
}

// Calls literals(bytes, count) and run(length) over one filtered scanline of n bytes: a run (3 to 258 bytes
// that repeat the bytes kRunDistance back) over every stretch of at least 3 such bytes (one more run for
// each 258, the one or two bytes left over as literals), literals between. The same tokens as a greedy
// parse byte by byte (a run wherever one starts, as long as it goes), read off the bit masks of RunBounds.
template <class Literals, class Run>
void Tokenize(const std::uint8_t* b, std::size_t n, std::size_t words, const std::uint64_t* begin,
              const std::uint64_t* end, Literals literals, Run run) {
  std::size_t p = 0;  // the first byte not coded yet
  for (std::size_t w = 0; w < words; ++w) {
    for (std::uint64_t m = begin[w]; m != 0; m &= m - 1) {
      std::size_t q = w * 64 + static_cast<std::size_t>(__builtin_ctzll(m));
      // The run's last byte: the first end bit from q on (end has a last word of 0 past n's bits, but every
      // run ends before n).
      std::size_t ew = q / 64;
      std::uint64_t e = end[ew] & (~std::uint64_t{0} << (q % 64));
      while (e == 0) e = end[++ew];
      const std::size_t last = ew * 64 + static_cast<std::size_t>(__builtin_ctzll(e));
      if (q > p) literals(b + p, q - p);
      std::size_t length = last + 1 - q;
      for (; length > 258; length -= 258, q += 258) run(258);
      if (length >= 3) {
        run(length);
      } else {
        literals(b + q, length);
      }
      p = last + 1;
    }
  }
  if (p < n) literals(b + p, n - p);
}

// The zlib stream of a width x height RGB image, appended to out. filter_row(y, line) writes row y's
// filtered scanline into line[0, 1 + 3 * width): 0 (none) for y = 0, then 2 (up) and each byte minus the one
// above; it may write up to 16 bytes more.
template <class FilterRow>
void DeflateScanlines(int width, int height, const FilterRow& filter_row, std::string* out) {
  const std::size_t n = static_cast<std::size_t>(width) * 3 + 1, words = (n + 63) / 64;
  std::vector<std::uint8_t> storage(kLineFront + n + kLineBack);
  std::uint8_t* const line = storage.data() + kLineFront;
  std::vector<std::uint64_t> eq(words + 1), begin(words), end(words + 1);
  auto equal_bits = &EqualBits;
#if defined(__SSE2__)
  if (Allowed(PngIsa::kAvx2)) equal_bits = &EqualBitsAvx2;
#endif
  auto scan = [&](int y) {
    filter_row(y, line);
    equal_bits(line, n, words, eq.data());
    RunBounds(eq.data(), words, begin.data(), end.data());
  };
  const auto& lengths_of = LengthCodes();

  std::vector<std::uint64_t> freq(kLitLenSymbols, 1);  // every symbol gets a code: the sample may miss some
  for (int y = 0; y < height; y += kHistogramRowStep) {
    scan(y);
    Tokenize(
        line, n, words, begin.data(), end.data(),
        [&](const std::uint8_t* s, std::size_t k) {
          for (std::size_t i = 0; i < k; ++i) ++freq[s[i]];
        },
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

  // The buffer sized by the sample's coded size, a quarter more: a bound of the worst case (twice the
  // pixels) would take far more memory than is written, every page of which a fresh process faults in.
  std::uint64_t sample_bits = 0;
  for (std::size_t c = 0; c < freq.size(); ++c) sample_bits += freq[c] * lit_len[c];
  const std::size_t estimate = static_cast<std::size_t>(sample_bits / 8) * kHistogramRowStep;
  BitWriter bits(estimate + estimate / 4 + 2 * n + 1024);
  bits.Put(1, 1);  // the final block
  bits.Put(2, 2);  // dynamic Huffman codes
  bits.Put(static_cast<std::uint32_t>(kLitLenSymbols - 257), 5);
  bits.Put(static_cast<std::uint32_t>(dist_len.size() - 1), 5);
  bits.Put(19 - 4, 4);
  for (const int s : kOrder) bits.Put(cl_len[static_cast<std::size_t>(s)], 3);
  for (const auto l : lit_len) bits.Put(cl_code[l], cl_len[l]);
  for (const auto l : dist_len) bits.Put(cl_code[l], cl_len[l]);
  // Each literal's code and length in one word; each run's symbol, extra bits and distance code as one bit
  // string.
  std::array<std::uint32_t, 256> lit{};
  for (std::size_t c = 0; c < 256; ++c) lit[c] = lit_code[c] | (std::uint32_t{lit_len[c]} << 16);
  std::array<std::uint32_t, 259> run_code{};
  std::array<std::uint8_t, 259> run_bits{};
  for (std::size_t l = 3; l <= 258; ++l) {
    const LengthCode& lc = lengths_of[l];
    const int len = lit_len[lc.symbol];
    run_code[l] = lit_code[lc.symbol] | (std::uint32_t{lc.extra} << len) |
                  (std::uint32_t{dist_code[2]} << (len + lc.extra_bits));
    run_bits[l] = static_cast<std::uint8_t>(len + lc.extra_bits + dist_len[2]);  // at most 15 + 5 + 1
  }
  auto put_literal = [&](std::uint32_t packed) { bits.Add(packed & 0xffff, static_cast<int>(packed >> 16)); };
  std::uint32_t adler_a = 1, adler_b = 0;
  auto adler = &Adler32Update;
#if defined(__SSE2__)
  if (Allowed(PngIsa::kAvx2)) adler = &Adler32UpdateAvx2;
#endif
  for (int y = 0; y < height; ++y) {
    bits.Reserve(2 * n);  // at most 15 + 5 + 1 bits per run of 3 bytes or 15 bits per literal byte
    scan(y);
    adler(&adler_a, &adler_b, line, n);
    Tokenize(
        line, n, words, begin.data(), end.data(),
        [&](const std::uint8_t* s, std::size_t k) {
          if (k <= 4) {
            // Most literal stretches of a map are 1 or 4 bytes long (a lone difference, and the 3 bytes after
            // it that differ from it): 4 codes, those past k of no bits, with no branch on k. (s may be read 3
            // bytes on: the line has room after it.)
            auto slot = [&](std::size_t i) { return lit[s[i]] & (0u - static_cast<std::uint32_t>(i < k)); };
            put_literal(slot(0));
            put_literal(slot(1));
            bits.Flush();  // 2 codes of at most 15 bits between flushes
            put_literal(slot(2));
            put_literal(slot(3));
            bits.Flush();
            return;
          }
          std::size_t i = 0;
          for (; i + 3 <= k; i += 3) {  // 3 codes of at most 15 bits between flushes
            put_literal(lit[s[i]]);
            put_literal(lit[s[i + 1]]);
            put_literal(lit[s[i + 2]]);
            bits.Flush();
          }
          for (; i < k; ++i) {
            put_literal(lit[s[i]]);
            bits.Flush();
          }
        },
        [&](std::size_t l) { bits.Put(run_code[l], run_bits[l]); });
  }
  bits.Put(lit_code[kEndOfBlock], lit_len[kEndOfBlock]);
  bits.Finish();
  out->reserve(out->size() + 2 + bits.Written() + 4 + 12 + 12);  // the stream, its Adler-32, IDAT's CRC, IEND
  out->push_back(0x78);  // deflate, 32 KiB window
  out->push_back(0x01);  // fastest; (0x78 * 256 + 0x01) % 31 == 0
  out->append(reinterpret_cast<const char*>(bits.data()), bits.Written());
  Put32(*out, (adler_b << 16) | adler_a);
}

template <class FilterRow>
std::optional<std::string> Encode(int width, int height, const FilterRow& filter_row, std::string* png) {
  if (width <= 0 || height <= 0) return std::string("empty image");
  png->clear();
  png->append("\x89PNG\r\n\x1a\n", 8);
  unsigned char ihdr[13] = {0, 0, 0, 0, 0, 0, 0, 0, 8, 2, 0, 0, 0};  // 8 bits, RGB, deflate, no interlace
  for (int k = 0; k < 4; ++k) {
    ihdr[k] = static_cast<unsigned char>((static_cast<std::uint32_t>(width) >> (24 - 8 * k)) & 0xff);
    ihdr[4 + k] = static_cast<unsigned char>((static_cast<std::uint32_t>(height) >> (24 - 8 * k)) & 0xff);
  }
  Chunk(*png, "IHDR", ihdr, sizeof(ihdr));
  // The IDAT chunk in place: its length once the stream is written, then the CRC of its type and data.
  const std::size_t length_at = png->size();
  Put32(*png, 0);
  png->append("IDAT", 4);
  DeflateScanlines(width, height, filter_row, png);
  const std::size_t size = png->size() - length_at - 8;
  for (int k = 0; k < 4; ++k) {
    (*png)[length_at + static_cast<std::size_t>(k)] = static_cast<char>((size >> (24 - 8 * k)) & 0xff);
  }
  const uLong crc =
      crc32(0L, reinterpret_cast<const Bytef*>(png->data() + length_at + 4), static_cast<uInt>(size + 4));
  Put32(*png, static_cast<std::uint32_t>(crc));
  Chunk(*png, "IEND", nullptr, 0);
  return std::nullopt;
}

// Row y of 32-bit pixels 0x00RRGGBB (native order, Cairo's RGB24) as RGB bytes, minus the row above's when
// above is not null, at dst (which takes 16 bytes more than 3 * width).
void XrgbRow(const std::uint8_t* row, const std::uint8_t* above, int width, std::uint8_t* dst) {
  std::uint32_t px = 0, up = 0;
  for (int x = 0; x < width; ++x, row += 4, dst += 3) {
    std::memcpy(&px, row, 4);
    if (above != nullptr) {
      std::memcpy(&up, above + 4 * static_cast<std::size_t>(x), 4);
      // Byte-wise px - up without borrows across bytes.
      px = ((px | 0x80808080u) - (up & 0x7f7f7f7fu)) ^ ((px ^ ~up) & 0x80808080u);
    }
    // R, G, B, 0 in memory order on a little-endian machine: one store, the 0 overwritten next pixel
    const std::uint32_t rgb0 = __builtin_bswap32(px << 8);
    std::memcpy(dst, &rgb0, 4);
  }
}

#if defined(__SSE2__)
// The same with SSSE3, four pixels at a time: a byte-wise subtraction and one shuffle to R, G, B order.
__attribute__((target("ssse3"))) void XrgbRowSsse3(const std::uint8_t* row, const std::uint8_t* above, int width,
                                                   std::uint8_t* dst) {
  const __m128i order = _mm_setr_epi8(2, 1, 0, 6, 5, 4, 10, 9, 8, 14, 13, 12, -1, -1, -1, -1);
  int x = 0;
  for (; x + 4 <= width; x += 4) {
    __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row + 4 * static_cast<std::size_t>(x)));
    if (above != nullptr) {
      v = _mm_sub_epi8(v, _mm_loadu_si128(reinterpret_cast<const __m128i*>(above + 4 * static_cast<std::size_t>(x))));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + 3 * static_cast<std::size_t>(x)), _mm_shuffle_epi8(v, order));
  }
  XrgbRow(row + 4 * static_cast<std::size_t>(x), above == nullptr ? nullptr : above + 4 * static_cast<std::size_t>(x),
          width - x, dst + 3 * static_cast<std::size_t>(x));
}

// The same with AVX2, eight pixels at a time: the shuffle works in 16-byte halves, each stored on its own.
__attribute__((target("avx2"))) void XrgbRowAvx2(const std::uint8_t* row, const std::uint8_t* above, int width,
                                                 std::uint8_t* dst) {
  const __m256i order = _mm256_setr_epi8(2, 1, 0, 6, 5, 4, 10, 9, 8, 14, 13, 12, -1, -1, -1, -1, 2, 1, 0, 6, 5, 4,
                                         10, 9, 8, 14, 13, 12, -1, -1, -1, -1);
  int x = 0;
  for (; x + 8 <= width; x += 8) {
    __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row + 4 * static_cast<std::size_t>(x)));
    if (above != nullptr) {
      v = _mm256_sub_epi8(
          v, _mm256_loadu_si256(reinterpret_cast<const __m256i*>(above + 4 * static_cast<std::size_t>(x))));
    }
    const __m256i rgb = _mm256_shuffle_epi8(v, order);
    std::uint8_t* out = dst + 3 * static_cast<std::size_t>(x);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out), _mm256_castsi256_si128(rgb));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 12), _mm256_extracti128_si256(rgb, 1));
  }
  _mm256_zeroupper();  // see Adler32UpdateAvx2
  XrgbRow(row + 4 * static_cast<std::size_t>(x), above == nullptr ? nullptr : above + 4 * static_cast<std::size_t>(x),
          width - x, dst + 3 * static_cast<std::size_t>(x));
}
#endif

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
  auto convert = &XrgbRow;
#if defined(__SSE2__)
  if (Allowed(PngIsa::kSsse3)) convert = &XrgbRowSsse3;
  if (Allowed(PngIsa::kAvx2)) convert = &XrgbRowAvx2;
#endif
  return Encode(
      width, height,
      [&](int y, std::uint8_t* line) {
        const std::uint8_t* row = xrgb + static_cast<std::size_t>(y) * stride;
        line[0] = y == 0 ? 0 : 2;  // none, then up
        convert(row, y == 0 ? nullptr : row - stride, width, line + 1);
      },
      png);
}

void SetPngIsaForTesting(PngIsa best) { g_isa_limit.store(best, std::memory_order_relaxed); }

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
