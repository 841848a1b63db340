// The similarity tests that decide whether the pixels between traced key pixels may be
// interpolated. Pure functions of the ends, so they can be fed synthetic rows in tests.
#pragma once

#include <cmath>

#include "interp/interpolator.h"
#include "render/renderer.h"

namespace rowtrace {

// Largest angle between the ends' normals that object mode still calls similar.
constexpr float kMaxNormalAngleDegrees = 10.0f;

// The test of `settings.similar` on 2 (a segment) or 4 (a block's corners) ends, whose
// display colours (ToDisplay8) the caller has worked out once:
// - the paper's (color): every channel of the ends' 8-bit display colours lies within
//   `threshold` (the paper's koef) of the others' (for two ends: |a - b| <= threshold per
//   channel);
// - object mode adds one object and material at every end, normals within
//   kMaxNormalAngleDegrees of each other, and one path signature, mixed at no end;
// - surface mode is object mode's test of the surfaces without the colours.
bool EndsSimilar(const Display8* displays, const PixelResult* const* ends, int count,
                 const InterpSettings& settings);

// The same test of two ends, their display colours worked out here.
bool EndsSimilar(const PixelResult& a, const PixelResult& b, const InterpSettings& settings);

}  // namespace rowtrace
