#include "core/png_segment.h"

#include <zlib.h>

#include <algorithm>
#include <cstdlib>
#include <memory>

#include "core/error.h"

namespace rowtrace {
namespace {

enum Filter : uint8_t { kNone = 0, kSub = 1, kUp = 2, kAverage = 3, kPaeth = 4 };
constexpr int kBytesPerPixel = 3;

inline int PaethPredictor(int a, int b, int c) {
  const int p = a + b - c;
  const int pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// Byte i of the row filtered by F, i >= kBytesPerPixel. Up, Average and Paeth read the
// row above; None and Sub never do, and get a null `above` on a segment's first row.
template <Filter F>
inline uint8_t Residual(const uint8_t* row, const uint8_t* above, size_t i) {
  int predicted = 0;
  if constexpr (F == kSub) predicted = row[i - kBytesPerPixel];
  if constexpr (F == kUp) predicted = above[i];
  if constexpr (F == kAverage) predicted = (row[i - kBytesPerPixel] + above[i]) / 2;
  if constexpr (F == kPaeth)
    predicted = PaethPredictor(row[i - kBytesPerPixel], above[i], above[i - kBytesPerPixel]);
  return static_cast<uint8_t>(row[i] - predicted);
}

// The same for the first pixel's bytes, whose left and above-left neighbours count as 0.
template <Filter F>
inline uint8_t FirstResidual(const uint8_t* row, const uint8_t* above, size_t i) {
  int predicted = 0;
  if constexpr (F == kUp) predicted = above[i];
  if constexpr (F == kAverage) predicted = above[i] / 2;
  if constexpr (F == kPaeth) predicted = PaethPredictor(0, above[i], 0);
  return static_cast<uint8_t>(row[i] - predicted);
}

// How the heuristic ranks a filter: the sum of the filtered bytes read as signed.
inline uint32_t SignedMagnitude(uint8_t v) { return v < 128 ? v : 256u - v; }

// One straight loop per filter, which the compiler can vectorise.
template <Filter F>
uint64_t FilteredSum(const uint8_t* row, const uint8_t* above, size_t n) {
  uint64_t sum = 0;
  for (size_t i = 0; i < kBytesPerPixel && i < n; ++i)
    sum += SignedMagnitude(FirstResidual<F>(row, above, i));
  // 32-bit partial sums vectorise better; each term is at most 128, so 2^24 of them fit.
  constexpr size_t kChunk = size_t{1} << 24;
  for (size_t start = kBytesPerPixel; start < n; start += kChunk) {
    const size_t end = std::min(n, start + kChunk);
    uint32_t part = 0;
    for (size_t i = start; i < end; ++i) part += SignedMagnitude(Residual<F>(row, above, i));
    sum += part;
  }
  return sum;
}

template <Filter F>
void WriteFiltered(const uint8_t* row, const uint8_t* above, size_t n, uint8_t* out) {
  out[0] = F;
  for (size_t i = 0; i < kBytesPerPixel && i < n; ++i) out[i + 1] = FirstResidual<F>(row, above, i);
  for (size_t i = kBytesPerPixel; i < n; ++i) out[i + 1] = Residual<F>(row, above, i);
}

// Writes the filter byte and filtered row with the smallest sum, the first such in filter
// order; `above` null allows None and Sub only.
void FilterRow(const uint8_t* row, const uint8_t* above, size_t n, uint8_t* out) {
  Filter best = kNone;
  uint64_t best_sum = FilteredSum<kNone>(row, above, n);
  const auto consider = [&](Filter f, uint64_t sum) {
    if (sum < best_sum) {
      best_sum = sum;
      best = f;
    }
  };
  consider(kSub, FilteredSum<kSub>(row, above, n));
  if (above) {
    consider(kUp, FilteredSum<kUp>(row, above, n));
    consider(kAverage, FilteredSum<kAverage>(row, above, n));
    consider(kPaeth, FilteredSum<kPaeth>(row, above, n));
  }
  switch (best) {
    case kNone:
      return WriteFiltered<kNone>(row, above, n, out);
    case kSub:
      return WriteFiltered<kSub>(row, above, n, out);
    case kUp:
      return WriteFiltered<kUp>(row, above, n, out);
    case kAverage:
      return WriteFiltered<kAverage>(row, above, n, out);
    case kPaeth:
      return WriteFiltered<kPaeth>(row, above, n, out);
  }
}

// A thread's deflate state, started once and reset for each segment. deflateReset leaves it
// as deflateInit2 would, so the bytes are the same. A fresh start per segment allocated a
// quarter megabyte that the thread's heap handed back on deflateEnd and took page faults
// for again: most of a 2-rank worker's system time on sequences (docs/bench/decisions.md).
class ThreadDeflater {
 public:
  explicit ThreadDeflater(int level) : level_(level) {
    if (deflateInit2(&z_, level, Z_DEFLATED, -15, 8, Z_DEFAULT_STRATEGY) != Z_OK)
      throw RuntimeFailure("cannot start zlib's deflate");
  }
  ~ThreadDeflater() { deflateEnd(&z_); }
  ThreadDeflater(const ThreadDeflater&) = delete;
  ThreadDeflater& operator=(const ThreadDeflater&) = delete;

  static z_stream& Reset(int level) {
    thread_local std::unique_ptr<ThreadDeflater> deflater;
    if (!deflater || deflater->level_ != level) deflater = std::make_unique<ThreadDeflater>(level);
    if (deflateReset(&deflater->z_) != Z_OK) throw RuntimeFailure("cannot reset zlib's deflate");
    return deflater->z_;
  }

 private:
  z_stream z_{};
  const int level_;
};

}  // namespace

PngSegment EncodePngSegment(const uint8_t* display, int width, int rows, int level) {
  const size_t row_bytes = static_cast<size_t>(width) * kBytesPerPixel;
  // Scratch kept by the thread, for the same reason as its deflate state.
  thread_local std::string filtered;
  filtered.resize(static_cast<size_t>(rows) * (row_bytes + 1));
  for (int y = 0; y < rows; ++y) {
    const uint8_t* row = display + static_cast<size_t>(y) * row_bytes;
    FilterRow(
        row, y > 0 ? row - row_bytes : nullptr, row_bytes,
        reinterpret_cast<uint8_t*>(filtered.data() + static_cast<size_t>(y) * (row_bytes + 1)));
  }

  PngSegment segment;
  segment.filtered_bytes = filtered.size();
  segment.adler = static_cast<uint32_t>(adler32(1, reinterpret_cast<const Bytef*>(filtered.data()),
                                                static_cast<uInt>(filtered.size())));
  z_stream& z = ThreadDeflater::Reset(level);
  segment.deflated.resize(deflateBound(&z, static_cast<uLong>(filtered.size())) + 16);
  z.next_in = reinterpret_cast<Bytef*>(filtered.data());
  z.avail_in = static_cast<uInt>(filtered.size());
  z.next_out = reinterpret_cast<Bytef*>(segment.deflated.data());
  z.avail_out = static_cast<uInt>(segment.deflated.size());
  // A sync flush ends on a byte boundary with a non-final block, so segments join.
  const int rc = deflate(&z, Z_SYNC_FLUSH);
  segment.deflated.resize(segment.deflated.size() - z.avail_out);
  if (rc != Z_OK || z.avail_in != 0) throw RuntimeFailure("zlib's deflate failed on a PNG segment");
  segment.crc = Crc32(segment.deflated.data(), segment.deflated.size());
  return segment;
}

PngStreamPieces PngStreamEnds(const std::vector<const PngSegment*>& segments) {
  PngStreamPieces pieces;
  // CMF 0x78: deflate with a 32 KiB window; FLG 0x9c: level 6's "default" flag, and the
  // check bits that make the pair a multiple of 31.
  pieces.head = std::string("\x78\x9c", 2);
  // The final block: an empty fixed-Huffman block with BFINAL set, as deflate writes it.
  pieces.tail = std::string("\x03\x00", 2);
  uint32_t adler = 1;
  for (const PngSegment* s : segments)
    adler = static_cast<uint32_t>(
        adler32_combine(adler, s->adler, static_cast<z_off_t>(s->filtered_bytes)));
  for (int shift = 24; shift >= 0; shift -= 8)
    pieces.tail += static_cast<char>((adler >> shift) & 0xff);
  pieces.head_crc = Crc32(pieces.head.data(), pieces.head.size());
  pieces.tail_crc = Crc32(pieces.tail.data(), pieces.tail.size());
  return pieces;
}

uint32_t Crc32(const void* bytes, size_t size, uint32_t crc) {
  return static_cast<uint32_t>(
      crc32(crc, static_cast<const Bytef*>(bytes), static_cast<uInt>(size)));
}

uint32_t Crc32Combine(uint32_t crc_a, uint32_t crc_b, uint64_t length_b) {
  return static_cast<uint32_t>(crc32_combine(crc_a, crc_b, static_cast<z_off_t>(length_b)));
}

}  // namespace rowtrace
