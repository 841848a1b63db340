// A pixel's light: its samples' rays from the camera, where the sampler places them, each
// traced by the scene's integrator, and averaged; uniformly, or adaptively where a pixel's
// corners disagree.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "accel/accel.h"
#include "core/color.h"
#include "render/camera.h"
#include "render/integrator.h"
#ifdef ROWTRACE_RAY_LOG
#include "render/ray_log.h"
#endif
#include "render/render_settings.h"
#include "render/sampler.h"
#include "scene/scene.h"

namespace rowtrace {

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
  ~Renderer();

  const RenderSettings& settings() const { return settings_; }
  const Scene& scene() const { return scene_; }
  const Accel& accel() const { return accel_; }
  const CameraModel& camera() const { return camera_; }

  // Traces pixels (xs[i], y), i < count, with all their samples; primary rays go to the
  // intersector in packets. The result of each pixel does not depend on its companions.
  // `first`, when given, receives each pixel's first sample ray and hit.
  void TracePixels(int y, const int* xs, int count, PixelResult* out, RayStats* stats,
                   FirstSample* first = nullptr) const;
  PixelResult TracePixel(int x, int y, RayStats* stats) const;

  // The primary ray of pixel (x, y)'s first sample, exactly as TracePixels casts it.
  Ray FirstSampleRay(int x, int y) const;
  bool Adaptive() const { return sampler_.Adaptive(); }
  // Samples a pixel of PixelResult::round `round` took; uniform sampling has round 0 only.
  int RoundSamples(int round) const { return sampler_.RoundSamples(round); }
  static constexpr int kMaxRounds = Sampler::kMaxRounds;
  struct SampleView;  // what one adaptive sample saw

#ifdef ROWTRACE_RAY_LOG
  // Records every ray packet into `log` from now on (nullptr stops); single thread only.
  void RecordRays(RayLog* log) { integrator_->RecordRays(log); }
#endif

 private:
  // `c`, or black when it is not finite, counted in `stats` with its pixel.
  static RGB SanitizeSample(RGB c, int x, int y, RayStats* stats) {
    return c.IsFinite() ? c : NonFiniteSample(x, y, stats);
  }
  static RGB NonFiniteSample(int x, int y, RayStats* stats);
  void TracePixelsUniform(int y, const int* xs, int count, PixelResult* out, RayStats* stats,
                          FirstSample* first) const;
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
  void ShadeSamples(int y, const Ray* rays, const SampleKey* keys, const int* xs_of, int n,
                    SampleView* views, RayStats* stats, Hit* hits_out) const;
  // The ray of film position (fx, fy) for sample `key`: through its point of the lens, when
  // the camera has one and a pixel takes more than one sample. One sample a pixel is the
  // pixel's centre seen through the lens's centre, as Tachyon renders without antialiasing.
  Ray SampleRay(float fx, float fy, const SampleKey& key) const {
    if (!sample_lens_) return camera_.GenerateRay(fx, fy);
    const UnitPoint2 lens = SamplePoint(key, SampleDimension::kLens, 0, 1, 0);
    return camera_.GenerateRay(fx, fy, lens.u, lens.v);
  }
  // The key of the sample adaptive sampling casts at lattice point (x, y).
  SampleKey CornerKey(int x, int y) const;

  const Scene& scene_;
  const Accel& accel_;
  RenderSettings settings_;
  uint64_t id_;  // unique to this renderer: names the corner rows a thread keeps
  CameraModel camera_;
  Sampler sampler_;
  bool sample_lens_;
  std::unique_ptr<Integrator> integrator_;
  bool noisy_;  // a lens or sampled light: a pixel's samples differ where its hits do not
};

}  // namespace rowtrace
