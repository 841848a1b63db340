// For the interpolation tests: an Interpolator's whole image, band by band, in one process.
#pragma once

#include <vector>

#include "interp/interpolator.h"

namespace rowtrace {

struct Rendered {
  std::vector<RGB> pixels;
  std::vector<PixelOrigin> origins;
  BandStats stats;
};

inline Rendered RenderAll(const Interpolator& bands) {
  Rendered r;
  const size_t n = static_cast<size_t>(bands.width()) * bands.height();
  r.pixels.resize(n);
  r.origins.resize(n);
  for (int b = 0; b < bands.BandCount(); ++b) {
    const size_t off = static_cast<size_t>(bands.FirstRow(b)) * bands.width();
    bands.RenderBand(b, r.pixels.data() + off, r.origins.data() + off, &r.stats);
  }
  return r;
}

}  // namespace rowtrace
