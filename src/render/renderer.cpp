#include "render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>

#include "core/check.h"
#include "core/hash_rng.h"
#include "core/instance_id.h"
#include "render/render_internal.h"

namespace rowtrace {

Renderer::Renderer(const Scene& scene, const Accel& accel, const RenderSettings& settings)
    : scene_(scene),
      accel_(accel),
      settings_(settings),
      id_(NextInstanceId()),
      camera_(scene.camera, settings.width, settings.height),
      sampler_(settings),
      sample_lens_(camera_.HasLens() && (sampler_.Adaptive() || settings.samples_per_pixel > 1)),
      integrator_(MakeIntegrator(scene, accel, settings)),
      noisy_(sample_lens_ || integrator_->Sampled()) {}

Renderer::~Renderer() = default;

RGB Renderer::NonFiniteSample(int x, int y, RayStats* stats) {
  ++stats->non_finite;
  stats->first_non_finite =
      std::min(stats->first_non_finite, static_cast<uint64_t>(y) << 32 | static_cast<uint32_t>(x));
  return RGB(0);
}

void Renderer::TracePixels(int y, const int* xs, int count, PixelResult* out, RayStats* stats,
                           FirstSample* first) const {
  if (Adaptive()) {
    TracePixelsAdaptive(y, xs, count, out, stats, first);
    return;
  }
  TracePixelsUniform(y, xs, count, out, stats, first);
}

void Renderer::TracePixelsUniform(int y, const int* xs, int count, PixelResult* out,
                                  RayStats* stats, FirstSample* first) const {
  const int spp = settings_.samples_per_pixel;
  const int grid = sampler_.grid();
  const float inv_spp = 1.0f / static_cast<float>(spp);
  // Samples go to the integrator in batches, in (pixel, sample) order; each pixel's sum is
  // taken in sample order, so grouping never changes a result.
  BatchArray<Ray, kShadeBatch> rays;
  BatchArray<Hit, kShadeBatch> hits;
  int owner[kShadeBatch];
  for (int i = 0; i < count; ++i) out[i] = PixelResult{};

  const long total = static_cast<long>(count) * spp;
  long next = 0;
  // Cursor over (pixel, sample) pairs, carried from one batch to the next.
  int pixel = 0, sample = 0;
  int cell_x = 0, cell_y = 0;  // the sample's stratum: (sample % grid, sample / grid)
  uint64_t pixel_hash =
      count > 0 ? PixelHash(static_cast<uint32_t>(xs[0]), static_cast<uint32_t>(y), settings_.seed)
                : 0;
  int sample_of[kShadeBatch];
  BatchArray<SampleKey, kShadeBatch> keys;
  while (next < total) {
    const int n = static_cast<int>(std::min<long>(kShadeBatch, total - next));
    for (int k = 0; k < n; ++k) {
      const int x = xs[pixel];
      const SampleOffset o =
          sampler_.Uniform(pixel_hash, static_cast<uint32_t>(sample), static_cast<uint32_t>(cell_x),
                           static_cast<uint32_t>(cell_y));
      keys[k] = SampleKey{pixel_hash, static_cast<uint32_t>(sample)};
      rays[k] = SampleRay(static_cast<float>(x) + o.dx, static_cast<float>(y) + o.dy, keys[k]);
      owner[k] = pixel;
      sample_of[k] = sample;
      if (++cell_x == grid) {
        cell_x = 0;
        ++cell_y;
      }
      if (++sample == spp && pixel + 1 < count) {
        sample = 0;
        cell_x = cell_y = 0;
        ++pixel;
        pixel_hash =
            PixelHash(static_cast<uint32_t>(xs[pixel]), static_cast<uint32_t>(y), settings_.seed);
      }
    }
    uint64_t sigs[kShadeBatch];
    BatchArray<RGB, kShadeBatch> colors;
    integrator_->TracePrimary(rays, keys, n, hits, sigs, colors, stats);
    for (int k = 0; k < n; ++k) {
      PixelResult& px = out[owner[k]];
      const RGB c = SanitizeSample(colors[k], xs[owner[k]], y, stats);
      if (sample_of[k] == 0) {
        if (first) first[owner[k]] = FirstSample{rays[k], hits[k]};
        px.color = c;
        px.signature = sigs[k];
        px.object = hits[k].object;
        px.material = hits[k].material;
        if (hits[k].valid()) {
          Vec3f ng = Normalize(hits[k].geometric_normal);
          if (Dot(ng, rays[k].dir) > 0) ng = -ng;
          px.normal = ng;
        }
      } else {
        px.color += c;
        if (sigs[k] != px.signature) px.signature = kMixedSignature;
      }
    }
    next += n;
  }
  if (spp > 1)
    for (int i = 0; i < count; ++i) out[i].color *= inv_spp;
}

// ---- adaptive sampling ----

Ray Renderer::FirstSampleRay(int x, int y) const {
  // Adaptive sampling starts from the pixel's top-left corner.
  if (Adaptive()) return SampleRay(static_cast<float>(x), static_cast<float>(y), CornerKey(x, y));
  const uint64_t hash =
      PixelHash(static_cast<uint32_t>(x), static_cast<uint32_t>(y), settings_.seed);
  const SampleOffset o = sampler_.Uniform(hash, 0, 0, 0);
  return SampleRay(static_cast<float>(x) + o.dx, static_cast<float>(y) + o.dy, SampleKey{hash, 0});
}

SampleKey Renderer::CornerKey(int x, int y) const {
  // Salted apart from the pixel's own samples, which share its hash.
  return SampleKey{
      Mix64(PixelHash(static_cast<uint32_t>(x), static_cast<uint32_t>(y), settings_.seed) ^
            0xc0a7e125ULL),
      SampleKey::kCornerSample | static_cast<uint32_t>((x & 1) + 2 * (y & 1))};
}

// What one sample saw, as adaptive sampling compares samples.
struct Renderer::SampleView {
  RGB color;
  Display8 display;
  uint64_t signature;
  uint32_t object;
  MaterialId material;
  Vec3f normal;  // geometric, facing the viewer; zero for a miss
  bool valid;

  // Fills in place: a view made on the stack and copied here was read back before its
  // pieces had landed, a stall that took most of ShadeSamples' time.
  void Set(const RGB& c, uint64_t sig, const Ray& ray, const Hit& hit) {
    color = c;
    display = ToDisplay8(c);
    signature = sig;
    object = hit.object;
    material = hit.material;
    valid = hit.valid();
    Vec3f n;  // zero for a miss
    if (valid) {
      n = Normalize(hit.geometric_normal);
      if (Dot(n, ray.dir) > 0) n = -n;
    }
    normal = n;
  }
  // Whether two samples hit different things: object, material, path signature (with the
  // checker cells along the path) or a normal turned by more than about 25 degrees.
  bool HitsDiffer(const SampleView& o) const {
    return signature != o.signature || object != o.object || material != o.material ||
           (valid && o.valid && Dot(normal, o.normal) < 0.9f);
  }
};

// One pixel's running sums over its inner samples. The display values are whole numbers,
// so their sums are exact.
struct Renderer::AdaptivePixel {
  int taken = 0, target = 0;
  uint64_t hash = 0;
  double sum[3] = {}, sum_sq[3] = {};
  RGB corners;  // the mean of the pixel's corners

  void Add(const SampleView& v) {
    const double d[3] = {static_cast<double>(v.display.r), static_cast<double>(v.display.g),
                         static_cast<double>(v.display.b)};
    for (int ch = 0; ch < 3; ++ch) {
      sum[ch] += d[ch];
      sum_sq[ch] += d[ch] * d[ch];
    }
  }

  // Whether the pixel may stop, past its first round (FirstRoundSamples): the standard
  // error of the mean (the samples' spread over the root of their count) must be at most
  // `threshold` in every channel. The spread is taken over the corners too: they saw why
  // the pixel was refined.
  bool Converged(double threshold) const {
    const double n = static_cast<double>(taken + 4);
    double worst = 0;
    for (int ch = 0; ch < 3; ++ch)
      worst = std::max(worst, (sum_sq[ch] - sum[ch] * sum[ch] / n) / (n - 1));
    return worst <= threshold * threshold * static_cast<double>(taken);
  }
};

void Renderer::ShadeSamples(int y, const Ray* rays, const SampleKey* keys, const int* xs_of, int n,
                            SampleView* views, RayStats* stats, Hit* hits_out) const {
  BatchArray<Hit, kShadeBatch> hits;
  uint64_t sigs[kShadeBatch];
  BatchArray<RGB, kShadeBatch> colors;
  integrator_->TracePrimary(rays, keys, n, hits, sigs, colors, stats);
  for (int k = 0; k < n; ++k) {
    const RGB c = SanitizeSample(colors[k], xs_of[k], y, stats);
    views[k].Set(c, sigs[k], rays[k], hits[k]);
    if (hits_out) hits_out[k] = hits[k];
  }
}

void Renderer::CastSamples(int y, const int* xs, const int* todo, int ntodo, AdaptivePixel* px,
                           PixelResult* out, RayStats* stats) const {
  BatchArray<Ray, kShadeBatch> rays;
  BatchArray<SampleKey, kShadeBatch> keys;
  int owner[kShadeBatch], sample_of[kShadeBatch];
  int n = 0;
  auto shade = [&] {
    BatchArray<SampleView, kShadeBatch> views;
    int x_of[kShadeBatch];
    for (int k = 0; k < n; ++k) x_of[k] = xs[owner[k]];
    ShadeSamples(y, rays, keys, x_of, n, views, stats, nullptr);
    for (int k = 0; k < n; ++k) {
      PixelResult& r = out[owner[k]];
      px[owner[k]].Add(views[k]);
      r.color = sample_of[k] == 0 ? views[k].color : r.color + views[k].color;
      if (views[k].signature != r.signature) r.signature = kMixedSignature;
    }
    n = 0;
  };
  for (int t = 0; t < ntodo; ++t) {
    const int i = todo[t];
    for (int sample = px[i].taken; sample < px[i].target; ++sample) {
      const SampleOffset o = sampler_.AdaptiveInner(px[i].hash, sample);
      keys[n] = SampleKey{px[i].hash, static_cast<uint32_t>(sample)};
      rays[n] = SampleRay(static_cast<float>(xs[i]) + o.dx, static_cast<float>(y) + o.dy, keys[n]);
      owner[n] = i;
      sample_of[n] = sample;
      if (++n == kShadeBatch) shade();
    }
    px[i].taken = px[i].target;
  }
  if (n > 0) shade();
}

// Corners a thread has cast, by lattice row: a corner is a pure function of its lattice
// point, so one kept from the row above equals one cast again, bit for bit.
struct CornerRow {
  int y = -1;
  std::vector<uint8_t> known;
  std::vector<Renderer::SampleView> views;
  std::vector<Hit> hits;
  void Reset(int row, int width) {
    y = row;
    known.assign(static_cast<size_t>(width) + 1, 0);
    views.resize(static_cast<size_t>(width) + 1);
    hits.resize(static_cast<size_t>(width) + 1);
  }
};
struct CornerCache {
  uint64_t owner = 0;  // Renderer::id_
  CornerRow rows[2];   // lattice rows y and y + 1 of the pixel row last sampled
};

// Round 0: the corners of each pixel, cast once per thread and lattice point. Pixels whose
// corners hit the same things and whose colours lie within twice the threshold take their
// mean; the rest go to `todo`.
int Renderer::SampleCorners(int y, const int* xs, int count, AdaptivePixel* px, PixelResult* out,
                            int* todo, RayStats* stats, FirstSample* first) const {
  static thread_local CornerCache cache;
  if (cache.owner != id_) cache = CornerCache{id_, {}};
  CornerRow* rows = cache.rows;
  if (rows[0].y != y) {
    if (rows[1].y == y)
      std::swap(rows[0], rows[1]);
    else
      rows[0].Reset(y, settings_.width);
  }
  if (rows[1].y != y + 1) rows[1].Reset(y + 1, settings_.width);
  constexpr int kMaxCorners = 4 * kAdaptiveChunk;
  BatchArray<Ray, kMaxCorners> rays;
  BatchArray<Hit, kMaxCorners> hits;
  BatchArray<SampleView, kMaxCorners> views;
  BatchArray<SampleKey, kMaxCorners> keys;
  int row_of[kMaxCorners], x_of[kMaxCorners];
  int n = 0;
  for (int row = 0; row < 2; ++row)
    for (int i = 0; i < count; ++i)
      for (int cx = xs[i]; cx <= xs[i] + 1; ++cx) {
        if (rows[row].known[cx]) continue;
        rows[row].known[cx] = 1;
        DCHECK_LT(n, kMaxCorners);
        keys[n] = CornerKey(cx, y + row);
        rays[n] = SampleRay(static_cast<float>(cx), static_cast<float>(y + row), keys[n]);
        row_of[n] = row;
        x_of[n++] = cx;
      }
  // Every corner keeps its hit: a later call for the same rows may ask for first samples.
  for (int k0 = 0; k0 < n; k0 += kShadeBatch)
    ShadeSamples(y, rays + k0, keys + k0, x_of + k0, std::min(kShadeBatch, n - k0), views + k0,
                 stats, hits + k0);
  for (int k = 0; k < n; ++k) {
    rows[row_of[k]].views[x_of[k]] = views[k];
    rows[row_of[k]].hits[x_of[k]] = hits[k];
  }
  const double span = 2 * static_cast<double>(settings_.adaptive_threshold);
  int ntodo = 0;
  for (int i = 0; i < count; ++i) {
    const int x = xs[i];
    const SampleView* c[4] = {&rows[0].views[x], &rows[0].views[x + 1], &rows[1].views[x],
                              &rows[1].views[x + 1]};
    PixelResult& r = out[i];
    r.color = (c[0]->color + c[1]->color + c[2]->color + c[3]->color) * 0.25f;
    r.object = c[0]->object;
    r.material = c[0]->material;
    r.normal = c[0]->normal;
    r.signature = c[0]->signature;
    r.round = 0;
    if (first) first[i] = FirstSample{FirstSampleRay(x, y), rows[0].hits[x]};
    uint8_t lo[3] = {255, 255, 255}, hi[3] = {0, 0, 0};
    bool hits_differ = false;
    for (const SampleView* v : c) {
      const uint8_t d[3] = {v->display.r, v->display.g, v->display.b};
      for (int ch = 0; ch < 3; ++ch)
        lo[ch] = std::min(lo[ch], d[ch]), hi[ch] = std::max(hi[ch], d[ch]);
      hits_differ = hits_differ || c[0]->HitsDiffer(*v);
    }
    if (hits_differ) r.signature = kMixedSignature;
    // Where the light is sampled, corners that agree say nothing of the noise inside: every
    // pixel takes its first round, and its error estimate decides.
    bool calm = !hits_differ && !noisy_;
    for (int ch = 0; ch < 3; ++ch) calm = calm && hi[ch] - lo[ch] <= span;
    if (calm) continue;
    // Only a refined pixel needs its sums: most pixels are calm, and clearing this scratch
    // for each of them cost more than their corner tests.
    AdaptivePixel& p = px[i];
    p.corners = r.color;
    p.taken = 0;
    for (int ch = 0; ch < 3; ++ch) p.sum[ch] = p.sum_sq[ch] = 0;
    for (const SampleView* v : c) p.Add(*v);
    p.hash = PixelHash(static_cast<uint32_t>(xs[i]), static_cast<uint32_t>(y), settings_.seed);
    p.target = sampler_.FirstRoundSamples();
    todo[ntodo++] = i;
  }
  return ntodo;
}

void Renderer::TracePixelsAdaptive(int y, const int* xs, int count, PixelResult* out,
                                   RayStats* stats, FirstSample* first) const {
  // Every decision reads the pixel's own corners and samples: its companions in a call
  // change which packets its rays travel in and which shared corners are cast once, never
  // its result. Inner samples are summed in sample order.
  BatchArray<AdaptivePixel, kAdaptiveChunk> px;
  int todo[kAdaptiveChunk];
  const int hi = settings_.adaptive_max;
  const double threshold = settings_.adaptive_threshold;
  for (int i0 = 0; i0 < count; i0 += kAdaptiveChunk) {
    const int n = std::min(kAdaptiveChunk, count - i0);
    int ntodo =
        SampleCorners(y, xs + i0, n, px, out + i0, todo, stats, first ? first + i0 : nullptr);
    for (int round = sampler_.FirstRound(); ntodo > 0; ++round) {
      CastSamples(y, xs + i0, todo, ntodo, px, out + i0, stats);
      int still = 0;
      for (int t = 0; t < ntodo; ++t) {
        AdaptivePixel& p = px[todo[t]];
        out[i0 + todo[t]].round = static_cast<uint8_t>(round);
        if (p.taken >= hi || p.Converged(threshold)) {
          // The corners count too, as one sample between them: on the pixel's edge they see
          // the pixel's mean for any bilinear image, but they are shared with neighbours and
          // straddle what crosses the boundary. Of no weight, a half, one and two samples,
          // one did best over the three scenes' 256-spp references (docs/interpolation.md).
          RGB& c = out[i0 + todo[t]].color;
          c = (c + p.corners) * (1.0f / (static_cast<float>(p.taken) + 1.0f));
          continue;
        }
        p.target = std::min(hi, 2 * p.taken);
        todo[still++] = todo[t];
      }
      ntodo = still;
    }
  }
}

PixelResult Renderer::TracePixel(int x, int y, RayStats* stats) const {
  PixelResult r;
  TracePixels(y, &x, 1, &r, stats);
  return r;
}

}  // namespace rowtrace
