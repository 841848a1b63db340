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

constexpr uint64_t HashCoords(uint32_t x, uint32_t y, uint32_t sample, uint64_t seed,
                              uint32_t dimension) {
  uint64_t h = Mix64(seed ^ 0x9e3779b97f4a7c15ULL);
  h = Mix64(h ^ ((static_cast<uint64_t>(x) << 32) | y));
  h = Mix64(h ^ ((static_cast<uint64_t>(sample) << 32) | dimension));
  return h;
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
constexpr SampleOffset StratifiedSample(uint32_t x, uint32_t y, uint32_t sample, uint32_t n,
                                        uint64_t seed) {
  if (n == 1) return {0.5f, 0.5f};  // one sample per pixel: the pixel centre, as with no AA
  const uint32_t cx = sample % n, cy = sample / n;
  const float jx = HashToUnitFloat(HashCoords(x, y, sample, seed, 0));
  const float jy = HashToUnitFloat(HashCoords(x, y, sample, seed, 1));
  return {(static_cast<float>(cx) + jx) / static_cast<float>(n),
          (static_cast<float>(cy) + jy) / static_cast<float>(n)};
}

}  // namespace rowtrace
