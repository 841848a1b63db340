#include "cluster/band_wire.h"

#include <zstd.h>

#include <cstring>

#include "core/error.h"
#include "core/progress.h"
#include "core/wire_bytes.h"

namespace rowtrace {
namespace {

// zstd's fastest level: on rendered rows nearly as small as its default level, at half the
// time, and smaller than LZ4 (docs/bench/decisions.md).
constexpr int kZstdLevel = 1;

std::string Compress(const void* bytes, size_t size) {
  std::string out(ZSTD_compressBound(size), '\0');
  const size_t n = ZSTD_compress(out.data(), out.size(), bytes, size, kZstdLevel);
  if (ZSTD_isError(n)) throw RuntimeFailure(std::string("zstd: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

void Decompress(const char* bytes, size_t size, void* out, size_t expected) {
  const size_t n = ZSTD_decompress(out, expected, bytes, size);
  if (ZSTD_isError(n) || n != expected)
    throw RuntimeFailure("malformed band message (its zstd data do not decode)");
}

// 8-bit rows: each byte less the same channel's byte one pixel to the left.
std::vector<uint8_t> DeltaRows(const uint8_t* display, int width, int rows) {
  const size_t row_bytes = static_cast<size_t>(width) * 3;
  std::vector<uint8_t> out(row_bytes * rows);
  for (int y = 0; y < rows; ++y) {
    const uint8_t* in = display + y * row_bytes;
    uint8_t* o = out.data() + y * row_bytes;
    for (size_t i = 0; i < row_bytes; ++i)
      o[i] = static_cast<uint8_t>(in[i] - (i >= 3 ? in[i - 3] : 0));
  }
  return out;
}

void UndeltaRows(uint8_t* rows_bytes, int width, int rows) {
  const size_t row_bytes = static_cast<size_t>(width) * 3;
  for (int y = 0; y < rows; ++y) {
    uint8_t* r = rows_bytes + y * row_bytes;
    for (size_t i = 3; i < row_bytes; ++i) r[i] = static_cast<uint8_t>(r[i] + r[i - 3]);
  }
}

// Float rows: bits XOR the left neighbour's (same channel), then byte planes, so that the
// slowly changing sign, exponent and high mantissa bytes of a row sit together.
std::vector<uint8_t> PlaneRows(const RGB* pixels, int width, int rows) {
  const size_t values = static_cast<size_t>(width) * rows * 3,
               row_values = static_cast<size_t>(width) * 3;
  std::vector<uint8_t> out(values * 4);
  const auto* in = reinterpret_cast<const float*>(pixels);
  for (size_t i = 0; i < values; ++i) {
    uint32_t bits, left = 0;
    std::memcpy(&bits, in + i, 4);
    if (i % row_values >= 3) std::memcpy(&left, in + i - 3, 4);
    bits ^= left;
    for (int b = 0; b < 4; ++b) out[b * values + i] = static_cast<uint8_t>(bits >> (8 * b));
  }
  return out;
}

void UnplaneRows(const uint8_t* planes, int width, int rows, RGB* pixels) {
  const size_t values = static_cast<size_t>(width) * rows * 3,
               row_values = static_cast<size_t>(width) * 3;
  auto* out = reinterpret_cast<float*>(pixels);
  for (size_t i = 0; i < values; ++i) {
    uint32_t bits = 0, left = 0;
    for (int b = 0; b < 4; ++b) bits |= static_cast<uint32_t>(planes[b * values + i]) << (8 * b);
    if (i % row_values >= 3) std::memcpy(&left, out + i - 3, 4);
    bits ^= left;
    std::memcpy(out + i, &bits, 4);
  }
}

}  // namespace

std::string ToString(Wire wire) {
  switch (wire) {
    case Wire::kPng:
      return "png";
    case Wire::kRgb8:
      return "rgb8";
    case Wire::kFloat:
      return "float";
    case Wire::kRaw:
      return "raw";
  }
  return "?";
}

Wire ParseWire(const std::string& name) {
  if (name == "png") return Wire::kPng;
  if (name == "rgb8") return Wire::kRgb8;
  if (name == "float") return Wire::kFloat;
  if (name == "raw") return Wire::kRaw;
  throw UsageError("expected auto, png, rgb8, float or raw, not '" + name + "'");
}

BandForm DeliveredForm(Wire wire) {
  switch (wire) {
    case Wire::kPng:
      return kBandPng;
    case Wire::kRgb8:
      return kBandDisplay;
    case Wire::kFloat:
    case Wire::kRaw:
      return kBandLinear;
  }
  return kBandLinear;
}

size_t AppendBand(std::string* message, Wire wire, const BandFacts& band, const RGB* pixels,
                  const PixelOrigin* origins, int width, int rows) {
  const double t0 = WallSeconds();
  const size_t pixel_count = static_cast<size_t>(width) * rows;
  PngSegment segment;  // png only: its checks go in the header
  std::string payload;
  switch (wire) {
    case Wire::kPng: {
      std::vector<uint8_t> display(pixel_count * 3);
      EncodeDisplay8(pixels, pixel_count, display.data());
      segment = EncodePngSegment(display.data(), width, rows);
      payload = std::move(segment.deflated);
      break;
    }
    case Wire::kRgb8: {
      std::vector<uint8_t> display(pixel_count * 3);
      EncodeDisplay8(pixels, pixel_count, display.data());
      const std::vector<uint8_t> delta = DeltaRows(display.data(), width, rows);
      payload = Compress(delta.data(), delta.size());
      break;
    }
    case Wire::kFloat: {
      const std::vector<uint8_t> planes = PlaneRows(pixels, width, rows);
      payload = Compress(planes.data(), planes.size());
      break;
    }
    case Wire::kRaw:
      payload.assign(reinterpret_cast<const char*>(pixels), pixel_count * sizeof(RGB));
      break;
  }
  const std::string map = origins ? Compress(origins, pixel_count) : std::string();
  const size_t start = message->size();
  WireWriter w(message);
  w.Put(band.band);
  w.Put(static_cast<uint8_t>(wire));
  w.Put(static_cast<uint8_t>(origins != nullptr));
  w.Put(band.rays);
  w.Put(band.seconds + (WallSeconds() - t0));  // the encoding is part of the band's cost
  if (wire == Wire::kPng) {
    w.Put(segment.adler);
    w.Put(segment.crc);
    w.Put(segment.filtered_bytes);
  }
  w.PutString(payload);
  if (origins) w.PutString(map);
  return message->size() - start;
}

size_t RawBandBytes(int width, int rows, bool with_origins) {
  // band, wire, map flag, rays, seconds, payload length; the map's length when it travels.
  constexpr size_t kHeader =
      sizeof(int32_t) + 2 + sizeof(uint64_t) + sizeof(double) + sizeof(uint32_t);
  const size_t pixels = static_cast<size_t>(width) * rows;
  return kHeader + pixels * sizeof(RGB) + (with_origins ? sizeof(uint32_t) + pixels : 0);
}

std::vector<BandFacts> AcceptBands(const std::string& message, FramePixels* frame,
                                   PixelOrigin* origins) {
  static_assert(sizeof(PixelOrigin) == 1, "the traced-pixel map travels as one byte a pixel");
  WireReader r(message, "band");
  std::vector<BandFacts> facts;
  const int width = frame->width;
  while (!r.AtEnd()) {
    const size_t start = r.Offset();
    BandFacts f;
    f.band = r.Get<int32_t>();
    const uint8_t wire_byte = r.Get<uint8_t>();
    const bool has_origins = r.Get<uint8_t>() != 0;
    f.rays = r.Get<uint64_t>();
    f.seconds = r.Get<double>();
    if (f.band < 0 || f.band >= frame->bands())
      throw RuntimeFailure("malformed band message (band " + std::to_string(f.band) + " of " +
                           std::to_string(frame->bands()) + ")");
    if (wire_byte < static_cast<uint8_t>(Wire::kPng) ||
        wire_byte > static_cast<uint8_t>(Wire::kRaw))
      throw RuntimeFailure("malformed band message (unknown form " + std::to_string(wire_byte) +
                           ")");
    const Wire wire = static_cast<Wire>(wire_byte);
    const int y0 = frame->FirstRow(f.band), rows = frame->RowsIn(f.band);
    const size_t pixel_count = static_cast<size_t>(width) * rows;
    const BandForm form = DeliveredForm(wire);
    if ((form == kBandLinear && frame->linear.width() == 0) ||
        (form == kBandDisplay && frame->display.empty()) ||
        (form == kBandPng && frame->segments.empty()))
      throw RuntimeFailure("band message in a form (" + ToString(wire) +
                           ") that this frame was not set up for");
    switch (wire) {
      case Wire::kPng: {
        PngSegment segment;
        segment.adler = r.Get<uint32_t>();
        segment.crc = r.Get<uint32_t>();
        segment.filtered_bytes = r.Get<uint64_t>();
        segment.deflated = r.GetString();
        if (segment.filtered_bytes !=
                static_cast<uint64_t>(rows) * (static_cast<size_t>(width) * 3 + 1) ||
            Crc32(segment.deflated.data(), segment.deflated.size()) != segment.crc)
          throw RuntimeFailure("malformed band message (a PNG segment of the wrong size or CRC)");
        frame->segments[f.band] = std::move(segment);
        break;
      }
      case Wire::kRgb8: {
        const uint32_t n = r.Get<uint32_t>();
        Decompress(r.GetBytes(n), n, frame->DisplayRow(y0), pixel_count * 3);
        UndeltaRows(frame->DisplayRow(y0), width, rows);
        break;
      }
      case Wire::kFloat: {
        const uint32_t n = r.Get<uint32_t>();
        std::vector<uint8_t> planes(pixel_count * 12);
        Decompress(r.GetBytes(n), n, planes.data(), planes.size());
        UnplaneRows(planes.data(), width, rows, frame->LinearRow(y0));
        break;
      }
      case Wire::kRaw: {
        const uint32_t n = r.Get<uint32_t>();
        if (n != pixel_count * sizeof(RGB))
          throw RuntimeFailure("malformed band message (raw rows of the wrong size)");
        std::memcpy(frame->LinearRow(y0), r.GetBytes(n), n);
        break;
      }
    }
    if (has_origins) {
      const uint32_t n = r.Get<uint32_t>();
      const char* bytes = r.GetBytes(n);
      if (origins) Decompress(bytes, n, origins + static_cast<size_t>(y0) * width, pixel_count);
    }
    frame->forms[f.band] |= form;
    f.bytes = r.Offset() - start;
    facts.push_back(f);
  }
  return facts;
}

void StoreBand(int band, uint8_t form, const RGB* pixels, FramePixels* frame,
               std::vector<uint8_t>* scratch) {
  const int y0 = frame->FirstRow(band), rows = frame->RowsIn(band);
  const size_t pixel_count = static_cast<size_t>(frame->width) * rows;
  if (form & kBandLinear) {
    if (frame->LinearRow(y0) != pixels)
      std::memcpy(frame->LinearRow(y0), pixels, pixel_count * sizeof(RGB));
  }
  if (form & (kBandDisplay | kBandPng)) {
    uint8_t* display;
    if (form & kBandDisplay) {
      display = frame->DisplayRow(y0);
    } else {
      scratch->resize(pixel_count * 3);
      display = scratch->data();
    }
    EncodeDisplay8(pixels, pixel_count, display);
    if (form & kBandPng) frame->segments[band] = EncodePngSegment(display, frame->width, rows);
  }
  frame->forms[band] |= form;
}

}  // namespace rowtrace
