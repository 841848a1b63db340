// Counter-based random numbers: every value is a pure function of its coordinates, so a
// pixel's samples never depend on which thread or rank rendered it, or in what order.
#pragma once

#include <cstdint>

namespace rowtrace {

// A strong 64-bit finaliser (splitmix64's), good enough to decorrelate neighbouring counters.
constexpr uint64_t Mix64(uint64_t v) {
  v ^= v >> 30;
  v *= 0xbf58476d1ce4e5b9ULL;
  v ^= v >> 27;
  v *= 0x94d049bb133111ebULL;
  v ^= v >> 31;
  return v;
}

// HashCoords(x, y, sample, seed, dim) == SampleHash(PixelHash(x, y, seed), sample, dim):
// the pixel's part is worked out once for all its samples.
constexpr uint64_t PixelHash(uint32_t x, uint32_t y, uint64_t seed) {
  return Mix64(Mix64(seed ^ 0x9e3779b97f4a7c15ULL) ^ ((static_cast<uint64_t>(x) << 32) | y));
}
constexpr uint64_t SampleHash(uint64_t pixel_hash, uint32_t sample, uint32_t dimension) {
  return Mix64(pixel_hash ^ ((static_cast<uint64_t>(sample) << 32) | dimension));
}
constexpr uint64_t HashCoords(uint32_t x, uint32_t y, uint32_t sample, uint64_t seed,
                              uint32_t dimension) {
  return SampleHash(PixelHash(x, y, seed), sample, dimension);
}

// Uniform float in [0, 1) from the top 24 bits of the hash (exactly representable).
constexpr float HashToUnitFloat(uint64_t h) {
  return static_cast<float>(h >> 40) * (1.0f / 16777216.0f);
}

// Position of sample `sample` (0 <= sample < n*n) inside the unit pixel square: the
// sample's own cell of an n x n grid, jittered within that cell.
struct SampleOffset {
  float dx, dy;
};
// The same, for a caller that walks the samples in order and keeps the cell (cx, cy) =
// (sample % n, sample / n) itself, sparing two integer divisions per sample.
constexpr SampleOffset StratifiedSampleInCell(uint64_t pixel_hash, uint32_t sample, uint32_t cx,
                                              uint32_t cy, uint32_t n) {
  if (n == 1) return {0.5f, 0.5f};  // one sample per pixel: the pixel centre, as with no AA
  const float jx = HashToUnitFloat(SampleHash(pixel_hash, sample, 0));
  const float jy = HashToUnitFloat(SampleHash(pixel_hash, sample, 1));
  return {(static_cast<float>(cx) + jx) / static_cast<float>(n),
          (static_cast<float>(cy) + jy) / static_cast<float>(n)};
}
constexpr SampleOffset StratifiedSample(uint64_t pixel_hash, uint32_t sample, uint32_t n) {
  return StratifiedSampleInCell(pixel_hash, sample, n > 1 ? sample % n : 0, n > 1 ? sample / n : 0,
                                n);
}
constexpr SampleOffset StratifiedSample(uint32_t x, uint32_t y, uint32_t sample, uint32_t n,
                                        uint64_t seed) {
  return StratifiedSample(PixelHash(x, y, seed), sample, n);
}

}  // namespace rowtrace
