// What a primary ray sees: an integrator traces it and the rays below it (shadow,
// reflected, transmitted) and says what light comes back along it. Whitted's model, with
// POV-Ray's names, shades the JSON, NFF and OBJ scenes; Tachyon's shades its .dat scenes.
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>

#include "accel/accel.h"
#include "core/color.h"
#include "core/ray.h"
#include "render/render_settings.h"
#include "render/sample_dimensions.h"
#include "scene/scene.h"

namespace rowtrace {

#ifdef ROWTRACE_RAY_LOG
struct RayLog;
#endif

struct RayStats {
  uint64_t primary = 0;
  uint64_t shadow = 0;        // to point lights
  uint64_t light_sample = 0;  // shadow rays to points of area lights
  uint64_t occlusion = 0;     // ambient occlusion's
  uint64_t secondary = 0;     // reflected and refracted
  // Samples whose radiance was not finite, set to black; and the first of their pixels in
  // row order, (y << 32) | x, the same whichever rank or thread met it.
  uint64_t non_finite = 0;
  uint64_t first_non_finite = UINT64_MAX;

  uint64_t Total() const { return primary + shadow + light_sample + occlusion + secondary; }
  RayStats& operator+=(const RayStats& o) {
    primary += o.primary;
    shadow += o.shadow;
    light_sample += o.light_sample;
    occlusion += o.occlusion;
    secondary += o.secondary;
    non_finite += o.non_finite;
    first_non_finite = std::min(first_non_finite, o.first_non_finite);
    return *this;
  }
};

// An integrator takes primary rays in batches of at most this many: a batch's shadow rays
// to each light, and its reflected and transmitted rays together, go to the intersector in
// dense packets.
constexpr int kShadeBatch = 64;

class Integrator {
 public:
  virtual ~Integrator() = default;

  // The closest hits of `count` (<= kShadeBatch) primary rays, the light each brings back,
  // and its path signature: a hash of what it and every ray below it hit, which the
  // interpolation and adaptive sampling compare. `keys` name each ray's sample, for the
  // effects that sample (area lights, ambient occlusion). A lane's results depend on its
  // ray and key alone.
  virtual void TracePrimary(const Ray* rays, const SampleKey* keys, int count, Hit* hits,
                            uint64_t* signatures, RGB* colors, RayStats* stats) const = 0;

  // Whether the light it brings back is sampled (area lights, ambient occlusion), and so
  // varies from one sample of a pixel to the next where the hits do not.
  virtual bool Sampled() const = 0;

#ifdef ROWTRACE_RAY_LOG
  // Records every ray packet sent to the intersector from now on (nullptr stops); single
  // thread only.
  virtual void RecordRays(RayLog* log) = 0;
#endif
};

// The scene's own shading model over `accel`; both must outlive it.
std::unique_ptr<Integrator> MakeIntegrator(const Scene& scene, const Accel& accel,
                                           const RenderSettings& settings);

}  // namespace rowtrace
