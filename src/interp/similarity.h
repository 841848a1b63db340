// The similarity tests that decide whether the pixels between traced key pixels may be
// interpolated. Pure functions of the ends, so they can be fed synthetic rows in tests.
#pragma once

#include <cmath>

#include "interp/band_renderer.h"
#include "render/renderer.h"

namespace rowtrace {

// Largest angle between the ends' normals that object mode still calls similar.
constexpr float kMaxNormalAngleDegrees = 10.0f;

// The paper's test: every channel of the ends' 8-bit display colours lies within `koef` of
// the others' (for two ends: |a - b| <= koef per channel).
bool ColorsSimilar(const PixelResult* const* ends, int count, int koef);
// The same test on display colours already worked out (ToDisplay8 of each end).
bool DisplaysSimilar(const Display8* ends, int count, int koef);

// The extra demands of object mode: one object and material at every end, normals within
// kMaxNormalAngleDegrees of each other, and one path signature, mixed at no end.
bool SurfacesSimilar(const PixelResult* const* ends, int count);

// The whole test of `settings.similar` on 2 (a segment) or 4 (a block's corners) ends.
bool EndsSimilar(const PixelResult* const* ends, int count, const InterpSettings& settings);

inline bool EndsSimilar(const PixelResult& a, const PixelResult& b, const InterpSettings& settings) {
  const PixelResult* ends[2] = {&a, &b};
  return EndsSimilar(ends, 2, settings);
}

}  // namespace rowtrace
