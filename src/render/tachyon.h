// Tachyon's shading, for its .dat scenes, as Tachyon 0.99 shades them (docs/scene-format.md,
// "Tachyon"): every surface two-sided; ambient times the colour; diffuse light from point,
// spot and directional lights with attenuation, through shadows dimmed by each transparent
// surface crossed; Blinn highlights tinted by the light (plastic) or the surface (metal),
// undimmed; mirror reflection; transparency straight through, added to the surface or
// blended (VMD's); outlines; fog; sky gradients; ambient occlusion; and Tachyon's quirks,
// among them the background added unscaled at the depth limit and its boxes' normals.
// Private to render/, reached through Integrator.
#pragma once

#include <cstdint>
#include <vector>

#include "render/integrator.h"
#include "render/tachyon_textures.h"

namespace rowtrace {

class TachyonIntegrator : public Integrator {
 public:
  TachyonIntegrator(const Scene& scene, const Accel& accel, const RenderSettings& settings);

  void TracePrimary(const Ray* rays, const SampleKey* keys, int count, Hit* hits,
                    uint64_t* signatures, RGB* colors, RayStats* stats) const override;
  bool Sampled() const override { return occlusion_.samples > 0; }
#ifdef ROWTRACE_RAY_LOG
  void RecordRays(RayLog*) override {}
#endif

 private:
  // What each ray of a batch carries down the tree.
  struct RayState {
    double path = 0;      // length travelled from the camera to the ray's origin
    int surfaces = 0;     // transparent surfaces it may still be seen through
    bool primary = true;  // a camera ray (VMD's planar fog)
    float weight = 1;     // the product of the factors along its path (--min-weight)
    uint32_t sample = 0;  // which of its pixel's samples it belongs to
  };
  struct Surface;

  // Traces and shades `count` <= kShadeBatch rays at `level` (the primary ray is 1):
  // their display colours, and their path signatures.
  void Shade(const Ray* rays, const Hit* hits, const RayState* states, int count, int level,
             uint64_t* signatures, RGB* colors, RayStats* stats) const;
  void Intersect(const Ray* rays, int count, Hit* hits, const LeftTriangle* left) const;
  // The hit's point, normal faced to the ray by Tachyon's rules, and texture colour.
  void SetUp(const Ray& ray, const Hit& hit, const RayState& state, Surface* s) const;
  // The diffuse light and the highlights the surfaces of the batch receive.
  void DirectLight(const Surface* surf, int count, RGB* diffuse, RGB* highlight,
                   RayStats* stats) const;
  // Ambient occlusion: the sky's light over each surface's hemisphere, at `level`.
  void Occlusion(const Surface* surf, const RayState* states, int count, int level, RGB* ambient,
                 RayStats* stats) const;
  RGB Background(const Ray& ray) const;
  RGB Fog(const Ray& ray, const RayState& state, float t, RGB color) const;

  const Scene& scene_;
  const Accel& accel_;
  const int max_depth_;
  const float min_weight_;
  const AmbientOcclusion occlusion_;  // the scene's, with --ao and --ao-distance
  const bool adaptive_;
  TachyonTextures textures_;
  Vec3f view_;  // the camera's view direction, for VMD's fog
  // Tachyon's directions for ambient occlusion: by sample, then level, each sample's
  // `ao_samples` in a row; a sample past the end starts again from the first.
  std::vector<Vec3f> ao_dirs_;
};

}  // namespace rowtrace
