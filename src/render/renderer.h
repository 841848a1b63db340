// Whitted ray tracing of single pixels: camera rays, antialiasing, shading.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "accel/accel.h"
#include "accel/isa.h"
#include "core/color.h"
#include "core/hash_rng.h"
#include "render/camera.h"
#include "scene/scene.h"

namespace rowtrace {

// Every packet of rays a render sends to the intersector, in order, for replaying the same
// queries through Embree alone (bench/). Recording is for one thread only.
struct RayLog {
  enum Kind : uint8_t { kClosest, kShadow };
  struct Packet {
    Kind kind;
    uint8_t count;
    uint32_t first;  // index into rays
  };
  std::vector<Ray> rays;
  std::vector<Packet> packets;
  void Add(Kind kind, const Ray* r, int n) {
    packets.push_back({kind, static_cast<uint8_t>(n), static_cast<uint32_t>(rays.size())});
    rays.insert(rays.end(), r, r + n);
  }
};

// The side of the n x n grid of a pixel's `samples` stratified samples; 0 when `samples`
// is not a perfect square.
int SampleGridSide(int samples);

struct RenderSettings {
  int width = 600;
  int height = 600;
  int samples_per_pixel = 1;  // a perfect square: n x n stratified, jittered samples
  int max_depth = 5;          // the primary ray is depth 1
  // A reflected or refracted ray whose weight, the largest channel of the product of the
  // reflection and transmission factors along its path, is below this is not cast
  // (POV-Ray's adc_bailout). 0 follows every ray to max_depth.
  float min_weight = 0;
  uint64_t seed = 0;
  // Adaptive sampling, on when adaptive_max > 0 (samples_per_pixel is then unused): a pixel
  // takes adaptive_min samples, then doubles them in rounds until the estimated error of its
  // mean is at most adaptive_threshold or it holds adaptive_max. The samples are cells of the
  // adaptive_max grid, taken in an order that spreads every prefix over the pixel.
  int adaptive_max = 0;  // a perfect square
  int adaptive_min = 2;
  float adaptive_threshold = 1.0f;  // standard error of the mean, 8-bit display units
};

struct RayStats {
  uint64_t primary = 0;
  uint64_t shadow = 0;
  uint64_t secondary = 0;  // reflected and refracted
  // Samples whose radiance was not finite, set to black; and the first of their pixels in
  // row order, (y << 32) | x, the same whichever rank or thread met it.
  uint64_t non_finite = 0;
  uint64_t first_non_finite = UINT64_MAX;

  uint64_t Total() const { return primary + shadow + secondary; }
  RayStats& operator+=(const RayStats& o) {
    primary += o.primary;
    shadow += o.shadow;
    secondary += o.secondary;
    non_finite += o.non_finite;
    first_non_finite = std::min(first_non_finite, o.first_non_finite);
    return *this;
  }
};

// What a traced pixel saw: its colour, and what the similarity test of the interpolation
// compares. `signature` hashes the objects first hit by the primary ray and by every
// reflected and refracted ray below it; pixels whose samples disagree get kMixedSignature.
struct PixelResult {
  RGB color;
  uint32_t object = kNoObject;  // first sample's primary hit
  MaterialId material = 0;
  Vec3f normal;  // shading normal of that hit, facing the viewer
  uint64_t signature = 0;
  uint8_t round = 0;  // adaptive sampling: the pixel took RoundSamples(round) samples
};
constexpr uint64_t kMixedSignature = ~uint64_t{0};

// A pixel's first sample: its primary ray and what that ray hit first, for callers that
// would otherwise cast the same ray again (the interpolation's thin-object guard).
struct FirstSample {
  Ray ray;
  Hit hit;
};

class Renderer {
 public:
  Renderer(const Scene& scene, const Accel& accel, const RenderSettings& settings);

  const RenderSettings& settings() const { return settings_; }
  const Scene& scene() const { return scene_; }
  const Accel& accel() const { return accel_; }
  const PinholeCamera& camera() const { return camera_; }

  // Traces pixels (xs[i], y), i < count, with all their samples; primary rays go to the
  // intersector in packets. The result of each pixel does not depend on its companions.
  // `first`, when given, receives each pixel's first sample ray and hit.
  void TracePixels(int y, const int* xs, int count, PixelResult* out, RayStats* stats,
                   FirstSample* first = nullptr) const;
  PixelResult TracePixel(int x, int y, RayStats* stats) const;

  // The primary ray of pixel (x, y)'s first sample, exactly as TracePixels casts it.
  Ray FirstSampleRay(int x, int y) const;
  bool Adaptive() const { return settings_.adaptive_max > 0; }
  // Samples a pixel of PixelResult::round `round` took; uniform sampling has round 0 only.
  int RoundSamples(int round) const;
  static constexpr int kMaxRounds = 16;
  struct SampleView;  // what one adaptive sample saw

  // Records every ray packet into `log` from now on (nullptr stops); single thread only.
#ifdef ROWTRACE_RAY_LOG
  void RecordRays(RayLog* log) { log_ = log; }
#endif

 private:
  // Rays are shaded in batches of up to this many. A batch's shadow rays to each light, and
  // its reflected and refracted rays together, are packed densely into Embree packets, so
  // that few packets travel with idle lanes.
  static constexpr int kShadeBatch = 64;
  // `left` (null: none) names the triangle each ray leaves.
  template <Isa I>
  void IntersectBatch(const Ray* rays, int count, Hit* hits, const LeftTriangle* left) const;
  // Primary rays, `count` <= kShadeBatch: their hits, colours and path signatures.
  template <Isa I>
  void TracePrimaryBatch(const Ray* rays, int count, Hit* hits, uint64_t* signatures, RGB* colors,
                         RayStats* stats) const;
  // Shades `count` (<= kShadeBatch) hits of rays at `depth`: direct light through packets of
  // shadow rays, then reflected and refracted rays as packets one level deeper. `signatures`
  // receives each ray's path signature, a hash of what it and every ray below it hit, built
  // from the bottom up. Each lane's colour and signature depend on that lane alone.
  // `weights` (null: all 1) are the rays' weights, for the min_weight cut-off.
  template <Isa I>
  void ShadeBatch(const Ray* rays, const Hit* hits, int count, int depth, const float* weights,
                  uint64_t* signatures, RGB* colors, RayStats* stats) const;
  struct Surface;
  // ShadeBatch's stages: each hit's point, normals, pigment and ambient term (the
  // background for a miss); the lights' share; the mirror and refracted rays' share.
  template <Isa I>
  void SetUpSurfaces(const Ray* rays, const Hit* hits, int count, int depth, uint64_t* signatures,
                     Surface* surf, RGB* colors) const;
  RGB MeshPigment(const TriangleMesh& mesh, const Material& m, const Ray& ray, const Hit& hit,
                  RGB pigment) const;
  template <Isa I>
  void AddDirectLight(const Hit* hits, int count, const Surface* surf, RGB* colors,
                      RayStats* stats) const;
  template <Isa I>
  void FollowSpecular(const Hit* hits, int count, int depth, const float* weights,
                      const Surface* surf, uint64_t* signatures, RGB* colors,
                      RayStats* stats) const;
  // `c`, or black when it is not finite, counted in `stats` with its pixel.
  static RGB SanitizeSample(RGB c, int x, int y, RayStats* stats) {
    return c.IsFinite() ? c : NonFiniteSample(x, y, stats);
  }
  static RGB NonFiniteSample(int x, int y, RayStats* stats);
  // The largest coordinate's magnitude on the sphere or cone `hit` struck: a hit point's
  // rounding scales with it, and secondary rays start kOffsetPerMagnitude of it off the
  // surface. (A triangle's rays start off its point instead: SetUpSurfaces.)
  float CurvedMagnitude(const Hit& hit) const {
    const auto largest = [](const Vec3f& p) {
      return std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)});
    };
    const uint32_t nspheres = scene_.FirstConeObject();
    if (hit.object < nspheres) {
      const Sphere& s = scene_.spheres[hit.object];
      return largest(s.center) + s.radius;
    }
    const Cone& c = scene_.cones[hit.object - nspheres];
    return std::max(largest(c.base), largest(c.apex)) + std::max(c.base_radius, c.apex_radius);
  }
  static constexpr float kOffsetPerMagnitude = 4e-6f;  // about 32 float steps
  // The shading templates run in the Accel's ISA: each is built once per ISA
  // (renderer_isa_body.h), and these pick the build.
  template <Isa I>
  void TracePixelsUniform(int y, const int* xs, int count, PixelResult* out, RayStats* stats,
                          FirstSample* first) const;
  template <Isa I>
  Ray FirstSampleRayUniform(int x, int y) const;
  void TracePrimaryBatchInIsa(const Ray* rays, int count, Hit* hits, uint64_t* signatures,
                              RGB* colors, RayStats* stats) const;
  static constexpr int kAdaptiveChunk = 64;  // pixels sampled together
  struct AdaptivePixel;
  void TracePixelsAdaptive(int y, const int* xs, int count, PixelResult* out, RayStats* stats,
                           FirstSample* first) const;
  int SampleCorners(int y, const int* xs, int count, AdaptivePixel* px, PixelResult* out, int* todo,
                    RayStats* stats, FirstSample* first) const;
  // Casts inner samples [taken, target) of each pixel of `todo` and adds them to it.
  void CastSamples(int y, const int* xs, const int* todo, int ntodo, AdaptivePixel* px,
                   PixelResult* out, RayStats* stats) const;
  // Traces and shades n <= kShadeBatch primary rays; `hits_out` (may be null) gets their hits.
  void ShadeSamples(int y, const Ray* rays, const int* xs_of, int n, SampleView* views,
                    RayStats* stats, Hit* hits_out) const;
  SampleOffset AdaptiveOffset(uint64_t pixel_hash, int sample) const;
  // The samples a refined pixel takes in its first round, and that round's number.
  int FirstRoundSamples() const;
  int FirstRound() const;

  const Scene& scene_;
  const Accel& accel_;
  RenderSettings settings_;
  uint64_t id_;  // unique to this renderer: names the corner rows a thread keeps
  PinholeCamera camera_;
  int grid_;                          // sqrt(samples_per_pixel), or sqrt(adaptive_max)
  std::vector<uint16_t> cell_order_;  // adaptive sampling: sample i lies in cell cell_order_[i]
  std::vector<float> phong_floor_;    // by material: SpecularPowerFloor of its shininess
#ifdef ROWTRACE_RAY_LOG
  RayLog* log_ = nullptr;
#endif
};

}  // namespace rowtrace
