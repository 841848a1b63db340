// Objects that a full trace shows but an interpolated render lacks.
//
// Object X is *shown* by a render at pixel p when p's first sample ray hits X first (the
// PixelResult::object of a full trace). X is *lost* when the full trace shows it at some
// pixel but the interpolated render traced no pixel that shows it: every pixel of X was
// interpolated from the colours of other pixels. Traced pixels are identical in both
// renders, so the full trace's objects are found with probe rays (the same first sample
// rays, unshaded) instead of a second render.
//
// The same test band by band (a band being Interpolator::BandHeight rows) says where an
// object went missing: (X, band) is lost when the full trace shows X in the band but no
// traced pixel of the band does. A thin pole lost in most rows but caught in one is not a
// lost object, yet it is lost in many bands.
#pragma once

#include <cstdint>
#include <vector>

#include "interp/interpolator.h"

namespace rowtrace {

struct LostObjects {
  uint64_t seen = 0;               // objects the full trace shows
  uint64_t lost = 0;               // of those, objects no traced pixel shows
  std::vector<uint32_t> lost_ids;  // ascending
  uint64_t band_pairs = 0;         // (object, band) pairs the full trace shows
  uint64_t lost_band_pairs = 0;    // of those, pairs no traced pixel of the band shows
};

// `origins`: how each pixel of the interpolated render got its value (width x height).
// Probes every pixel of `source`, with TBB threads.
LostObjects CountLostObjects(const PixelSource& source, int width, int height, int band_height,
                             const std::vector<PixelOrigin>& origins);

}  // namespace rowtrace
