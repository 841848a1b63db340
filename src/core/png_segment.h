// PNG's image data cut into segments that can be made apart and joined by concatenation,
// in the manner of pigz: each segment is the PNG-filtered bytes of a run of rows,
// deflated on its own and ended by a sync flush, with its Adler-32 and the CRC-32 of its
// deflated bytes. Segment boundaries are given by row numbers, so the same rows always
// make the same bytes, whichever thread or rank encodes them; a file is then its header,
// the segments in row order and a short tail (image/image_io.cpp writes it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/color.h"

namespace rowtrace {

// zlib level of every segment: fewer bytes than level 1 on rendered frames, for little
// time (docs/bench/decisions.md, docs/bench/wire.md).
constexpr int kPngDeflateLevel = 6;

struct PngSegment {
  std::string deflated;  // raw deflate blocks, not final, ending byte-aligned
  uint32_t adler = 1;    // Adler-32 of the filtered bytes
  uint32_t crc = 0;      // CRC-32 of `deflated`
  uint64_t filtered_bytes = 0;
  bool empty() const { return filtered_bytes == 0; }
};

// Encodes `rows` rows of 8-bit RGB, `width` pixels each, stored one after another. Each row
// gets the PNG filter whose output has the smallest sum of absolute values; the first row
// of a segment can only use None or Sub, as the row above belongs to another segment.
PngSegment EncodePngSegment(const uint8_t* display, int width, int rows,
                            int level = kPngDeflateLevel);

// The zlib stream that the segments in order make: header, segments, final empty block,
// Adler-32 of everything. Each piece is handed to `write` with its CRC-32.
struct PngStreamPieces {
  std::string head;  // zlib header
  std::string tail;  // final block and Adler-32
  uint32_t head_crc = 0, tail_crc = 0;
};
PngStreamPieces PngStreamEnds(const std::vector<const PngSegment*>& segments);

uint32_t Crc32(const void* bytes, size_t size, uint32_t crc = 0);
// CRC-32 of A then B, from CRC(A), CRC(B) and B's length.
uint32_t Crc32Combine(uint32_t crc_a, uint32_t crc_b, uint64_t length_b);

}  // namespace rowtrace
