#include "interp/lost_objects.h"

#include <algorithm>

#include "accel/parallel.h"
#include "core/error.h"

namespace rowtrace {

LostObjects CountLostObjects(const PixelSource& source, int width, int height, int band_height,
                             const std::vector<PixelOrigin>& origins) {
  if (origins.size() != static_cast<size_t>(width) * height)
    throw RuntimeFailure("lost objects: the traced-pixel map does not cover the image");
  std::vector<uint32_t> objects(static_cast<size_t>(width) * height);
  ParallelFor(0, height, 1, [&](int lo, int hi) {
    std::vector<int> xs(static_cast<size_t>(width));
    std::vector<ProbeHit> hits(static_cast<size_t>(width));
    for (int x = 0; x < width; ++x) xs[x] = x;
    for (int y = lo; y != hi; ++y) {
      source.Probe(y, xs.data(), width, hits.data());
      for (int x = 0; x < width; ++x) objects[static_cast<size_t>(y) * width + x] = hits[x].object;
    }
  });
  uint32_t max_id = 0;
  for (uint32_t o : objects)
    if (o != kNoObject) max_id = std::max(max_id, o);
  std::vector<uint8_t> seen(static_cast<size_t>(max_id) + 1, 0), shown(seen.size(), 0);
  for (size_t i = 0; i < objects.size(); ++i) {
    if (objects[i] == kNoObject) continue;
    seen[objects[i]] = 1;
    if (origins[i] != PixelOrigin::kInterpolated) shown[objects[i]] = 1;
  }
  LostObjects result;
  for (uint32_t id = 0; id < seen.size(); ++id) {
    if (!seen[id]) continue;
    ++result.seen;
    if (!shown[id]) result.lost_ids.push_back(id);
  }
  result.lost = result.lost_ids.size();
  // Band by band: stamps record the last band in which an object was seen and shown.
  std::vector<int> seen_in(seen.size(), -1), shown_in(seen.size(), -1);
  for (int band = 0; band * band_height < height; ++band) {
    const int y1 = std::min(height, (band + 1) * band_height);
    for (size_t i = static_cast<size_t>(band) * band_height * width;
         i < static_cast<size_t>(y1) * width; ++i) {
      const uint32_t o = objects[i];
      if (o == kNoObject) continue;
      seen_in[o] = band;
      if (origins[i] != PixelOrigin::kInterpolated) shown_in[o] = band;
    }
    for (size_t id = 0; id < seen.size(); ++id) {
      if (seen_in[id] != band) continue;
      ++result.band_pairs;
      if (shown_in[id] != band) ++result.lost_band_pairs;
    }
  }
  return result;
}

}  // namespace rowtrace
