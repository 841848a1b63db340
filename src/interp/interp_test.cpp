#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "accel/accel.h"
#include "accel/parallel.h"
#include "cluster/frame.h"
#include "interp/interpolator.h"
#include "interp/lost_objects.h"
#include "interp/render_all_test.h"
#include "interp/similarity.h"
#include "render/renderer.h"
#include "scene/builtin_scenes.h"

namespace rowtrace {
namespace {

// A synthetic image as a pixel source: tracing returns the stored pixel, probing its object.
class ImageSource : public PixelSource {
 public:
  ImageSource(int width, int height)
      : width_(width), pixels_(static_cast<size_t>(width) * height) {}
  PixelResult& at(int x, int y) { return pixels_[static_cast<size_t>(y) * width_ + x]; }
  void Trace(int y, const int* xs, int count, PixelResult* out, RayStats* stats) const override {
    for (int i = 0; i < count; ++i) out[i] = pixels_[static_cast<size_t>(y) * width_ + xs[i]];
    stats->primary += static_cast<uint64_t>(count);
  }
  void Probe(int y, const int* xs, int count, ProbeHit* out) const override {
    for (int i = 0; i < count; ++i) {
      out[i].object = pixels_[static_cast<size_t>(y) * width_ + xs[i]].object;
      out[i].surface = out[i].object;
    }
  }

 private:
  int width_;
  std::vector<PixelResult> pixels_;
};

InterpSettings Settings(int step, InterpMode mode, Similarity similar, int koef = 3) {
  InterpSettings s;
  s.step = step;
  s.mode = mode;
  s.similar = similar;
  s.threshold = koef;
  s.thin_guard = similar == Similarity::kObject;
  return s;
}

PixelResult Surface(RGB color, uint32_t object = 1) {
  PixelResult p;
  p.color = color;
  p.object = object;
  p.normal = Vec3f(0, 0, -1);
  p.signature = 42;
  return p;
}

TEST(InterpKeys, EveryStepAndTheLastPixel) {
  int keys[8];
  ASSERT_EQ(KeyCount(11, 3), 5);
  ASSERT_EQ(KeyColumns(11, 3, keys), 5);
  EXPECT_EQ(std::vector<int>(keys, keys + 5), (std::vector<int>{0, 3, 6, 9, 10}));
  ASSERT_EQ(KeyCount(10, 3), 4);
  ASSERT_EQ(KeyColumns(10, 3, keys), 4);
  EXPECT_EQ(std::vector<int>(keys, keys + 4), (std::vector<int>{0, 3, 6, 9}));
  EXPECT_EQ(KeyColumns(1, 4, keys), 1);
}

TEST(InterpSimilarity, ColorTestIsPerChannelOnDisplayValues) {
  const PixelResult a = Surface(RGB(DecodeDisplay8(100), DecodeDisplay8(50), DecodeDisplay8(0)));
  const PixelResult b = Surface(RGB(DecodeDisplay8(103), DecodeDisplay8(47), DecodeDisplay8(3)));
  const PixelResult c = Surface(RGB(DecodeDisplay8(104), DecodeDisplay8(50), DecodeDisplay8(0)));
  InterpSettings s = Settings(3, InterpMode::kRow, Similarity::kColor, 3);
  EXPECT_TRUE(EndsSimilar(a, b, s));
  EXPECT_FALSE(EndsSimilar(a, c, s));
  s.threshold = 4;
  EXPECT_TRUE(EndsSimilar(a, c, s));
}

// Surface mode is object mode's surface test alone: ends of one surface are similar
// however their noisy colours differ, and ends of two surfaces are not, however alike.
TEST(InterpSimilarity, SurfaceTestIgnoresColourAndDemandsOneSurface) {
  const InterpSettings s = Settings(3, InterpMode::kRow, Similarity::kSurface);
  const PixelResult a = Surface(RGB(0.5f), 1);
  PixelResult b = a;
  b.color = RGB(0.1f, 0.9f, 0.3f);
  EXPECT_TRUE(EndsSimilar(a, b, s));
  EXPECT_FALSE(EndsSimilar(a, b, Settings(3, InterpMode::kRow, Similarity::kObject)));
  b = a;
  b.object = 2;
  EXPECT_FALSE(EndsSimilar(a, b, s));
  b = a;
  b.signature = kMixedSignature;
  EXPECT_FALSE(EndsSimilar(a, b, s));
}

TEST(InterpSimilarity, ObjectTestDemandsOneSurfaceAndPath) {
  const InterpSettings s = Settings(3, InterpMode::kRow, Similarity::kObject);
  const PixelResult a = Surface(RGB(0.5f), 1);
  PixelResult b = a;
  EXPECT_TRUE(EndsSimilar(a, b, s));
  b.object = 2;
  EXPECT_FALSE(EndsSimilar(a, b, s));
  b = a;
  b.material = 3;
  EXPECT_FALSE(EndsSimilar(a, b, s));
  b = a;
  b.signature = kMixedSignature;
  EXPECT_FALSE(EndsSimilar(a, b, s));
  b = a;
  b.signature = 43;
  EXPECT_FALSE(EndsSimilar(a, b, s));
  b = a;
  b.normal = Normalize(Vec3f(0, 0.25f, -1));  // 14 degrees off
  EXPECT_FALSE(EndsSimilar(a, b, s));
  b.normal = Normalize(Vec3f(0, 0.1f, -1));  // 5.7 degrees off
  EXPECT_TRUE(EndsSimilar(a, b, s));
  // Colour-only accepts all of them.
  b.object = 2;
  EXPECT_TRUE(EndsSimilar(a, b, Settings(3, InterpMode::kRow, Similarity::kColor)));
}

// The paper's decisions, worked out by hand for one row of 11 pixels, step 3, koef 3:
// keys 0, 3, 6, 9, 10; pairs (0,3) differ by 3 (interpolate), (3,6) by 4 in green (trace),
// (6,9) by 0 (interpolate, though a different colour lies between), (9,10) have no gap.
TEST(InterpRow, ColorTestGivesThePapersDecisions) {
  const int v[11][3] = {{10, 10, 10}, {99, 0, 0},   {0, 99, 0},     {13, 7, 10},
                        {0, 0, 0},    {0, 0, 0},    {13, 11, 10},   {200, 200, 200},
                        {200, 0, 0},  {13, 11, 10}, {250, 250, 250}};
  ImageSource* src = new ImageSource(11, 1);
  std::shared_ptr<const PixelSource> keep(src);
  for (int x = 0; x < 11; ++x)
    src->at(x, 0) = Surface(RGB(DecodeDisplay8(static_cast<uint8_t>(v[x][0])),
                                DecodeDisplay8(static_cast<uint8_t>(v[x][1])),
                                DecodeDisplay8(static_cast<uint8_t>(v[x][2]))),
                            static_cast<uint32_t>(x));
  const Interpolator bands(keep, 11, 1, Settings(3, InterpMode::kRow, Similarity::kColor));
  const Rendered r = RenderAll(bands);
  std::string got;
  for (PixelOrigin o : r.origins)
    got += o == PixelOrigin::kTraced ? 'K' : (o == PixelOrigin::kInterpolated ? 'i' : 'T');
  EXPECT_EQ(got, "KiiKTTKiiKK");
  EXPECT_EQ(r.stats.traced_pixels, 7u);
  EXPECT_EQ(r.stats.interpolated_pixels, 4u);
  // Interpolated in linear radiance between the ends.
  const RGB a = src->at(0, 0).color, b = src->at(3, 0).color;
  EXPECT_EQ(r.pixels[1], Lerp(a, b, 1.0f / 3));
  EXPECT_EQ(r.pixels[2], Lerp(a, b, 2.0f / 3));
  // The object test refuses (6, 9): different objects at the ends.
  const Interpolator object(keep, 11, 1, Settings(3, InterpMode::kRow, Similarity::kObject));
  const Rendered o = RenderAll(object);
  for (int x = 0; x < 11; ++x) EXPECT_NE(o.origins[x], PixelOrigin::kInterpolated) << x;
}

// One row of 17 pixels at step 16, an edge between pixels 10 and 11, worked out by hand.
// The paper's row mode traces all 15 between the keys. Bisect traces 8, the middle; (0, 8)
// agree and are filled; (8, 16) do not: it traces 12; (8, 12) do not: 10; (8, 10) agree,
// (10, 12) has one pixel left and is traced; (12, 16) agree.
TEST(InterpBisect, SplitsAFailedSegmentAtItsMiddle) {
  ImageSource* src = new ImageSource(17, 1);
  std::shared_ptr<const PixelSource> keep(src);
  const RGB dark(DecodeDisplay8(40)), light(DecodeDisplay8(200));
  for (int x = 0; x < 17; ++x) src->at(x, 0) = x <= 10 ? Surface(dark, 1) : Surface(light, 2);
  auto decisions = [&](InterpMode mode, Similarity sim) {
    const Rendered r = RenderAll(Interpolator(keep, 17, 1, Settings(16, mode, sim)));
    std::string got;
    for (PixelOrigin o : r.origins)
      got += o == PixelOrigin::kTraced ? 'K' : (o == PixelOrigin::kInterpolated ? 'i' : 'T');
    for (int x = 0; x < 17; ++x) EXPECT_EQ(r.pixels[x], src->at(x, 0).color) << got << " " << x;
    EXPECT_EQ(r.stats.traced_pixels + r.stats.interpolated_pixels, 17u);
    return got;
  };
  EXPECT_EQ(decisions(InterpMode::kRow, Similarity::kColor), "KTTTTTTTTTTTTTTTK");
  EXPECT_EQ(decisions(InterpMode::kBisect, Similarity::kColor), "KiiiiiiiTiTTTiiiK");
  // The object test and its guard decide alike here: each filled run lies on one object.
  EXPECT_EQ(decisions(InterpMode::kBisect, Similarity::kObject), "KiiiiiiiTiTTTiiiK");
}

void ExpectExactFill(const std::function<RGB(int, int)>& color, float tolerance) {
  const int w = 23, h = 17;
  ImageSource* src = new ImageSource(w, h);
  std::shared_ptr<const PixelSource> keep(src);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) src->at(x, y) = Surface(color(x, y));
  for (InterpMode mode : {InterpMode::kRow, InterpMode::kBisect, InterpMode::kBlock})
    for (int step : {2, 3, 4, 7, 16}) {
      const Interpolator bands(keep, w, h, Settings(step, mode, Similarity::kObject, 255));
      const Rendered r = RenderAll(bands);
      EXPECT_GT(r.stats.interpolated_pixels, 0u);
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
          const RGB got = r.pixels[static_cast<size_t>(y) * w + x], want = color(x, y);
          if (tolerance == 0) {
            ASSERT_EQ(got, want) << ToString(mode) << " step " << step << " at " << x << "," << y;
          } else {
            ASSERT_NEAR(got.r, want.r, tolerance)
                << ToString(mode) << " step " << step << " at " << x << "," << y;
            ASSERT_NEAR(got.g, want.g, tolerance);
            ASSERT_NEAR(got.b, want.b, tolerance);
          }
        }
    }
}

TEST(InterpRow, FlatRegionHasNoError) {
  ExpectExactFill([](int, int) { return RGB(0.3f, 0.5f, 0.7f); }, 0);
}

TEST(InterpRow, LinearGradientHasNoError) {
  // Linear in x and y (bilinear interpolation is exact for it), up to float rounding.
  ExpectExactFill(
      [](int x, int y) { return RGB(0.01f * x + 0.02f * y, 0.5f - 0.01f * x, 0.2f + 0.03f * y); },
      2e-6f);
}

TEST(InterpBlock, ThinFeatureBetweenKeysIsCaughtByTheGuard) {
  // A one-pixel column of another object, off the key grid.
  const int w = 17, h = 13;
  ImageSource* src = new ImageSource(w, h);
  std::shared_ptr<const PixelSource> keep(src);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      src->at(x, y) = x == 5 ? Surface(RGB(0.5f), 7) : Surface(RGB(0.5f), 1);
  for (InterpMode mode : {InterpMode::kRow, InterpMode::kBisect, InterpMode::kBlock}) {
    const Rendered guarded =
        RenderAll(Interpolator(keep, w, h, Settings(4, mode, Similarity::kObject)));
    const Rendered paper =
        RenderAll(Interpolator(keep, w, h, Settings(4, mode, Similarity::kColor)));
    for (int y = 0; y < h; ++y) {
      EXPECT_NE(guarded.origins[static_cast<size_t>(y) * w + 5], PixelOrigin::kInterpolated) << y;
      if (y % 4 != 0 && y != h - 1 && mode == InterpMode::kBlock) {
        EXPECT_EQ(paper.origins[static_cast<size_t>(y) * w + 5], PixelOrigin::kInterpolated) << y;
      }
    }
  }
}

class InterpScene : public ::testing::Test {
 protected:
  Rendered Render(const Scene& scene, int w, int h, int spp, const InterpSettings& interp,
                  int threads) {
    RenderSettings rs;
    rs.width = w;
    rs.height = h;
    rs.samples_per_pixel = spp;
    rs.max_depth = scene.max_depth;
    const Accel accel(scene);
    FloatModeGuard guard;
    const Renderer renderer(scene, accel, rs);
    const Interpolator bands(renderer, interp);
    RunOptions run;
    run.progress = false;
    run.keep_origins = true;
    const FrameResult f = RenderFrameLocal(bands, run, threads);
    Rendered r;
    r.pixels = f.pixels.linear.pixels();
    r.origins = f.origins;
    r.stats = f.stats;
    if (interp.step > 1)
      lost_ = CountLostObjects(bands.source(), w, h, bands.BandHeight(), f.origins);
    return r;
  }
  LostObjects lost_;
};

TEST_F(InterpScene, TracedPixelsAreIdenticalToStepOne) {
  const Scene s = MakeWhittedScene();
  const Rendered full = Render(s, 90, 60, 4, Settings(1, InterpMode::kRow, Similarity::kObject), 2);
  for (InterpMode mode : {InterpMode::kRow, InterpMode::kBisect, InterpMode::kBlock})
    for (Similarity sim : {Similarity::kColor, Similarity::kObject}) {
      const Rendered r =
          Render(s, 90, 60, 4, Settings(mode == InterpMode::kBisect ? 8 : 3, mode, sim), 2);
      size_t traced = 0;
      for (size_t i = 0; i < r.pixels.size(); ++i) {
        if (r.origins[i] == PixelOrigin::kInterpolated) continue;
        ++traced;
        ASSERT_EQ(r.pixels[i], full.pixels[i])
            << "pixel " << i << " " << ToString(mode) << " " << ToString(sim);
      }
      EXPECT_EQ(traced, r.stats.traced_pixels);
      EXPECT_EQ(r.stats.traced_pixels + r.stats.interpolated_pixels, r.pixels.size());
      EXPECT_LT(traced, r.pixels.size());
    }
}

TEST_F(InterpScene, SameImageForOneAndTwoThreads) {
  const Scene s = MakeWhittedScene();
  for (InterpMode mode : {InterpMode::kRow, InterpMode::kBisect, InterpMode::kBlock}) {
    const int step = mode == InterpMode::kBisect ? 8 : 3;
    const Rendered one = Render(s, 97, 61, 4, Settings(step, mode, Similarity::kObject), 1);
    const Rendered two = Render(s, 97, 61, 4, Settings(step, mode, Similarity::kObject), 2);
    ASSERT_EQ(one.pixels, two.pixels) << ToString(mode);
    ASSERT_EQ(one.origins, two.origins) << ToString(mode);
  }
}

TEST_F(InterpScene, ProbeSeesTheObjectOfTheFirstSample) {
  const Scene s = MakeThinScene();
  RenderSettings rs;
  rs.width = 200;
  rs.height = 4;
  rs.samples_per_pixel = 4;
  const Accel accel(s);
  const Renderer renderer(s, accel, rs);
  const RendererSource source(renderer);
  std::vector<int> xs(200);
  for (int x = 0; x < 200; ++x) xs[x] = x;
  std::vector<PixelResult> traced(200);
  std::vector<ProbeHit> probed(200);
  RayStats stats;
  for (int y = 0; y < 4; ++y) {
    renderer.TracePixels(y, xs.data(), 200, traced.data(), &stats);
    source.Probe(y, xs.data(), 200, probed.data());
    for (int x = 0; x < 200; ++x) ASSERT_EQ(probed[x].object, traced[x].object) << x << "," << y;
  }
}

// The guard reads a traced pixel's probe off its own first sample instead of casting the
// ray again; the two must agree to the bit, surface key included (checker floor, glass).
TEST_F(InterpScene, TracedPixelsProbeAsTheProbeRay) {
  for (const Scene& s : {MakeWhittedScene(), MakeThinScene()}) {
    RenderSettings rs;
    rs.width = 160;
    rs.height = 40;
    rs.samples_per_pixel = 4;
    const Accel accel(s);
    const Renderer renderer(s, accel, rs);
    const RendererSource source(renderer);
    std::vector<int> xs(160);
    for (int x = 0; x < 160; ++x) xs[x] = x;
    std::vector<PixelResult> traced(160), plain(160);
    std::vector<ProbeHit> from_trace(160), probed(160);
    RayStats stats;
    uint64_t probe_rays = 0;
    for (int y = 0; y < 40; ++y) {
      source.TraceAndProbe(y, xs.data(), 160, traced.data(), from_trace.data(), &stats,
                           &probe_rays);
      source.Trace(y, xs.data(), 160, plain.data(), &stats);
      source.Probe(y, xs.data(), 160, probed.data());
      for (int x = 0; x < 160; ++x) {
        ASSERT_EQ(from_trace[x].object, probed[x].object) << x << "," << y;
        ASSERT_EQ(from_trace[x].surface, probed[x].surface) << x << "," << y;
        ASSERT_EQ(traced[x].color, plain[x].color) << x << "," << y;
      }
    }
    EXPECT_EQ(probe_rays, 0u);
  }
}

// A thread keeps a block band's closing key row for the band below; rendering the bands
// bottom up (nothing kept is ever used) must give the same pixels and origins.
TEST_F(InterpScene, KeptKeyRowsChangeNothing) {
  const Scene s = MakeWhittedScene();
  RenderSettings rs;
  rs.width = 97;
  rs.height = 61;
  rs.samples_per_pixel = 4;
  const Accel accel(s);
  FloatModeGuard guard;
  const Renderer renderer(s, accel, rs);
  for (Similarity sim : {Similarity::kColor, Similarity::kObject})
    for (int step : {2, 3, 4}) {
      const Interpolator bands(renderer, Settings(step, InterpMode::kBlock, sim));
      const Rendered down = RenderAll(bands);
      Rendered up;
      up.pixels.resize(down.pixels.size());
      up.origins.resize(down.origins.size());
      for (int b = bands.BandCount() - 1; b >= 0; --b) {
        const size_t off = static_cast<size_t>(bands.FirstRow(b)) * bands.width();
        bands.RenderBand(b, up.pixels.data() + off, up.origins.data() + off, &up.stats);
      }
      ASSERT_EQ(down.pixels, up.pixels) << "step " << step << " " << ToString(sim);
      ASSERT_EQ(down.origins, up.origins) << "step " << step << " " << ToString(sim);
      EXPECT_EQ(down.stats.traced_pixels, up.stats.traced_pixels);
      EXPECT_LT(down.stats.rays.primary, up.stats.rays.primary);  // the kept rows were used
    }
}

// On `thin` (poles and wires 0.3 to 3 pixels wide at 600x600), row step 4, 1 spp: the
// guard loses nothing, not even in one row; the paper's colour test loses one object
// altogether (its every pixel interpolated from the wall) and objects in 1185 of the 3704
// (object, row) pairs. With 4 spp (rowtrace render thin --aa 4 --step 4 --similar color
// --check-lost) it loses no whole object but 812 of 4341 object-rows.
TEST_F(InterpScene, ThinObjectsAreNotLostWithTheGuard) {
  const Scene s = MakeThinScene();
  Render(s, 600, 600, 1, Settings(4, InterpMode::kRow, Similarity::kObject), 0);
  EXPECT_EQ(lost_.lost, 0u);
  EXPECT_EQ(lost_.lost_band_pairs, 0u);
  EXPECT_GE(lost_.seen, 10u);
  Render(s, 600, 600, 1, Settings(4, InterpMode::kBlock, Similarity::kObject), 0);
  EXPECT_EQ(lost_.lost, 0u);
  EXPECT_EQ(lost_.lost_band_pairs, 0u);

  Render(s, 600, 600, 1, Settings(4, InterpMode::kRow, Similarity::kColor), 0);
  EXPECT_GT(lost_.lost, 0u);
  EXPECT_GT(lost_.lost_band_pairs, 100u);
  std::printf(
      "thin, row step 4, colour test, 1 spp: %llu of %llu objects lost, and in %llu of %llu "
      "object-rows\n",
      static_cast<unsigned long long>(lost_.lost), static_cast<unsigned long long>(lost_.seen),
      static_cast<unsigned long long>(lost_.lost_band_pairs),
      static_cast<unsigned long long>(lost_.band_pairs));
}

}  // namespace
}  // namespace rowtrace
