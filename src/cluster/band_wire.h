// How finished bands travel from a worker to the root, several to a message. A band goes
// in one of four forms (--wire):
//   png   its PNG segment (core/png_segment.h): the bytes the file will hold;
//   rgb8  its 8-bit sRGB rows, each byte less its left neighbour's, by zstd;
//   float its float rows losslessly: each value's bits XORed with its left neighbour's,
//         split into byte planes, by zstd;
//   raw   its float rows as they are (12 bytes a pixel).
// The traced-pixel map, when asked for, goes beside the pixels, by zstd. Every form is
// exact, so the root's file is the same whichever is used (docs/cluster.md).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/frame_pixels.h"
#include "interp/interpolator.h"

namespace rowtrace {

enum class Wire : uint8_t { kPng = 1, kRgb8 = 2, kFloat = 3, kRaw = 4 };
std::string ToString(Wire wire);
// "png", "rgb8", "float" or "raw"; throws UsageError naming --wire otherwise.
Wire ParseWire(const std::string& name);
// The band form a wire delivers to the root.
BandForm DeliveredForm(Wire wire);

// What travels with a band besides its pixels.
struct BandFacts {
  int32_t band = 0;
  uint64_t rays = 0;
  double seconds = 0;  // to render it; AppendBand adds its encoding
  uint64_t bytes = 0;  // its share of the message (AcceptBands fills it in)
};

// Appends `band` to a message in the form `wire`: `pixels` and (when not null) `origins`
// hold its rows, `width` pixels each. Returns the bytes the band added.
size_t AppendBand(std::string* message, Wire wire, const BandFacts& band, const RGB* pixels,
                  const PixelOrigin* origins, int width, int rows);

// What AppendBand gives a band of `rows` rows on the raw wire: its header and 12 bytes a
// pixel, plus one a pixel for the map when it travels (an upper bound: the map is
// compressed).
size_t RawBandBytes(int width, int rows, bool with_origins);

// Stores every band of `message` into `frame` (and `origins`, a width x height map, when
// not null), checked against the frame's shape; the frame must have storage for the
// forms that arrive (FramePixels::Allocate). Returns each band's facts; throws
// RuntimeFailure on a malformed message.
std::vector<BandFacts> AcceptBands(const std::string& message, FramePixels* frame,
                                   PixelOrigin* origins);

// Stores a band rendered in this process into `frame` in the form `form` (BandForm
// bits, allocated beforehand): what a band sent over a wire would become, without the
// wire. Threads may store different bands at once. `scratch` is reused between calls.
void StoreBand(int band, uint8_t form, const RGB* pixels, FramePixels* frame,
               std::vector<uint8_t>* scratch);

}  // namespace rowtrace
