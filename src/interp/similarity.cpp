#include "interp/similarity.h"

#include <algorithm>

namespace rowtrace {

namespace {

const float kMinNormalCos = std::cos(Radians(kMaxNormalAngleDegrees));

bool DisplaysSimilar(const Display8* ends, int count, int threshold) {
  int lo[3] = {255, 255, 255}, hi[3] = {0, 0, 0};
  for (int i = 0; i < count; ++i) {
    const Display8& d = ends[i];
    const int v[3] = {d.r, d.g, d.b};
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], v[c]);
      hi[c] = std::max(hi[c], v[c]);
    }
  }
  return hi[0] - lo[0] <= threshold && hi[1] - lo[1] <= threshold && hi[2] - lo[2] <= threshold;
}

bool SurfacesSimilar(const PixelResult* const* ends, int count) {
  const PixelResult& first = *ends[0];
  for (int i = 0; i < count; ++i) {
    const PixelResult& e = *ends[i];
    if (e.object != first.object || e.material != first.material) return false;
    if (e.signature == kMixedSignature || e.signature != first.signature) return false;
  }
  // The background has no normal; one object with one signature is all it can share.
  if (first.object == kNoObject) return true;
  for (int i = 0; i < count; ++i)
    for (int j = i + 1; j < count; ++j)
      if (Dot(ends[i]->normal, ends[j]->normal) < kMinNormalCos) return false;
  return true;
}

}  // namespace

bool EndsSimilar(const Display8* displays, const PixelResult* const* ends, int count,
                 const InterpSettings& settings) {
  if (settings.similar == Similarity::kSurface) return SurfacesSimilar(ends, count);
  if (!DisplaysSimilar(displays, count, settings.threshold)) return false;
  return settings.similar == Similarity::kColor || SurfacesSimilar(ends, count);
}

bool EndsSimilar(const PixelResult& a, const PixelResult& b, const InterpSettings& settings) {
  const Display8 displays[2] = {ToDisplay8(a.color), ToDisplay8(b.color)};
  const PixelResult* ends[2] = {&a, &b};
  return EndsSimilar(displays, ends, 2, settings);
}

}  // namespace rowtrace
