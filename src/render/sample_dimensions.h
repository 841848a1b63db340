// The random numbers a sample draws beyond its place on the film: 2D points in named
// dimensions (the lens, each light, the occlusion rays), each a pure function of the pixel,
// the sample's index, the dimension, the stream within it (the bounce and the light) and
// the point's number, on Owen-scrambled Sobol points (core/sobol.h). The points one sample
// draws in a dimension, and those of the pixel's other samples, are one sequence: a pixel
// of n samples with m occlusion rays each spreads its n m rays as 2D Sobol points do.
#pragma once

#include <cstdint>

#include "core/hash_rng.h"
#include "core/sobol.h"

namespace rowtrace {

enum class SampleDimension : uint32_t { kLens = 1, kLight = 2, kOcclusion = 3 };

// Which sample of which pixel a primary ray carries; the rays below it carry it on.
struct SampleKey {
  uint64_t pixel_hash = 0;  // PixelHash, salted apart for the corners adaptive sampling casts
  // The sample's index in its pixel; a corner that adaptive sampling casts (and its four
  // pixels share) has kCornerSample plus its lattice point's parity, (x & 1) + 2 (y & 1),
  // so that a pixel's four corners differ.
  uint32_t sample = 0;
  static constexpr uint32_t kCornerSample = 0x80000000u;
};

// Point `j` of the `count` that sample `key` draws in `dimension`'s stream `stream`.
inline UnitPoint2 SamplePoint(const SampleKey& key, SampleDimension dimension, uint32_t stream,
                              uint32_t count, uint32_t j) {
  const uint64_t seed = Mix64(key.pixel_hash ^ 0x5ab1e5eedULL) ^
                        (static_cast<uint64_t>(dimension) << 56) ^
                        (static_cast<uint64_t>(stream) << 24);
  return ScrambledSobol2D(seed, key.sample * count + j);
}

// A stream per bounce and light: the light's index below, the ray's depth above.
constexpr uint32_t SampleStream(int depth, uint32_t light = 0) {
  return (static_cast<uint32_t>(depth) << 20) ^ light;
}

}  // namespace rowtrace
