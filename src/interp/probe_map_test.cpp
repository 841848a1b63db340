#include "interp/probe_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <vector>

#include "accel/accel.h"
#include "accel/parallel.h"
#include "interp/interpolator.h"
#include "interp/render_all_test.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"

namespace rowtrace {
namespace {

RenderSettings Settings(int w, int h, bool adaptive) {
  RenderSettings rs;
  rs.width = w;
  rs.height = h;
  rs.samples_per_pixel = 4;
  if (adaptive) rs.adaptive_max = 16;
  return rs;
}

// Whatever the map says of a footprint, every probe ray in it agrees: a miss where it says
// all miss, and a miss or a listed surface where it lists surfaces. Footprints of one pixel
// and of the 3 x 3 interiors of step-4 blocks, under uniform and adaptive sampling (whose
// first sample lies at the pixel's corner), through both intersectors.
TEST(ProbeMap, EveryProbeIsWhatTheMapSays) {
  for (const Scene& s : {MakeWhittedScene(), MakeThinScene(), MakeImbalanceScene()})
    for (int variant = 0; variant < 3; ++variant) {
      const bool adaptive = variant == 1;
      const int w = 240, h = 160;
      FloatModeGuard float_mode;
      const Accel accel(s, variant == 2 ? Intersector::kEmbree : Intersector::kAuto);
      const Renderer renderer(s, accel, Settings(w, h, adaptive));
      const RendererSource source(renderer);
      std::vector<int> xs(w);
      for (int x = 0; x < w; ++x) xs[x] = x;
      std::vector<ProbeHit> probes(static_cast<size_t>(w) * h);
      for (int y = 0; y < h; ++y)
        source.Probe(y, xs.data(), w, &probes[static_cast<size_t>(y) * w]);
      size_t known = 0, misses = 0, surfaces = 0;
      for (int size : {1, 3})
        for (int y0 = 0; y0 + size <= h; y0 += size == 1 ? 1 : 4)
          for (int x0 = 0; x0 + size <= w; x0 += size == 1 ? 1 : 4) {
            uint32_t keys[ProbeMap::kMaxKeys];
            int count;
            const Footprint f =
                source.ProbeFootprint(x0, y0, x0 + size - 1, y0 + size - 1, keys, &count);
            if (f == Footprint::kUnknown) continue;
            ++known;
            for (int y = y0; y < y0 + size; ++y)
              for (int x = x0; x < x0 + size; ++x) {
                const ProbeHit& p = probes[static_cast<size_t>(y) * w + x];
                const bool miss = p.surface == MissedProbe().surface && p.object == kNoObject;
                misses += miss;
                surfaces += !miss;
                if (f == Footprint::kAllMiss) {
                  ASSERT_TRUE(miss) << s.name << " " << x << "," << y;
                } else {
                  ASSERT_TRUE(miss || std::find(keys, keys + count, p.surface) != keys + count)
                      << s.name << " " << x << "," << y;
                }
              }
          }
      // The map must know something for the test to test anything: whitted's sky, the
      // cells of its floor, the wall behind thin's poles, imbalance's empty quarters.
      EXPECT_GT(known, static_cast<size_t>(w) * h / 4) << s.name;
      EXPECT_GT(surfaces, 0u) << s.name;
      if (s.name != "thin") {
        EXPECT_GT(misses, 0u) << s.name;
      }
    }
}

// The renderer's source with the map hidden: every probe is cast.
class Unmapped : public PixelSource {
 public:
  explicit Unmapped(const RendererSource& s) : s_(s) {}
  void Trace(int y, const int* xs, int count, PixelResult* out, RayStats* stats) const override {
    s_.Trace(y, xs, count, out, stats);
  }
  void Probe(int y, const int* xs, int count, ProbeHit* out) const override {
    s_.Probe(y, xs, count, out);
  }

 private:
  const RendererSource& s_;
};

// On these scenes the probes the map spares would have decided nothing differently: the
// guarded image, and which pixels were traced, are those of a probe per filled pixel.
TEST(ProbeMap, SparedProbesChangeNoPixel) {
  for (const Scene& s : {MakeWhittedScene(), MakeThinScene()})
    for (InterpMode mode : {InterpMode::kRow, InterpMode::kBlock}) {
      const int w = 300, h = 200;
      FloatModeGuard float_mode;
      const Accel accel(s);
      const Renderer renderer(s, accel, Settings(w, h, false));
      InterpSettings is;
      is.step = mode == InterpMode::kBlock ? 4 : 3;
      is.mode = mode;
      is.similar = Similarity::kObject;
      is.thin_guard = true;
      auto mapped = std::make_shared<RendererSource>(renderer);
      const Rendered a = RenderAll(Interpolator(mapped, w, h, is));
      const Rendered b = RenderAll(Interpolator(std::make_shared<Unmapped>(*mapped), w, h, is));
      ASSERT_EQ(a.pixels, b.pixels) << s.name << " " << ToString(mode);
      ASSERT_EQ(a.origins, b.origins) << s.name << " " << ToString(mode);
      EXPECT_LT(a.stats.probe_rays, b.stats.probe_rays / 2) << s.name << " " << ToString(mode);
    }
}

}  // namespace
}  // namespace rowtrace
