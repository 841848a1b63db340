// Whitted's shading with POV-Ray's names (scene/scene.h's Material): ambient, Lambert and
// Phong under point lights with hard, filtered shadows, mirror reflection and refraction
// with Fresnel. Private to render/: the shading is built once per ISA (whitted_isa_body.h)
// and reached through Integrator.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "accel/isa.h"
#include "render/integrator.h"

namespace rowtrace {

class WhittedIntegrator : public Integrator {
 public:
  WhittedIntegrator(const Scene& scene, const Accel& accel, const RenderSettings& settings);

  void TracePrimary(const Ray* rays, const SampleKey* keys, int count, Hit* hits,
                    uint64_t* signatures, RGB* colors, RayStats* stats) const override;
  bool Sampled() const override { return sampled_; }
#ifdef ROWTRACE_RAY_LOG
  void RecordRays(RayLog* log) override { log_ = log; }
#endif

  // The ISA builds' entry: TracePrimary in the Accel's ISA.
  template <Isa I>
  void TracePrimaryBatch(const Ray* rays, const SampleKey* keys, int count, Hit* hits,
                         uint64_t* signatures, RGB* colors, RayStats* stats) const;

 private:
  // `left` (null: none) names the triangle each ray leaves.
  template <Isa I>
  void IntersectBatch(const Ray* rays, int count, Hit* hits, const LeftTriangle* left) const;
  // Shades `count` (<= kShadeBatch) hits of rays at `depth`: direct light through packets of
  // shadow rays, then reflected and refracted rays as packets one level deeper. `signatures`
  // receives each ray's path signature, a hash of what it and every ray below it hit, built
  // from the bottom up. Each lane's colour and signature depend on that lane alone.
  // `weights` (null: all 1) are the rays' weights, for the min_weight cut-off; `keys` name
  // the samples the rays belong to (null when nothing in the scene is sampled).
  template <Isa I>
  void ShadeBatch(const Ray* rays, const SampleKey* keys, const Hit* hits, int count, int depth,
                  const float* weights, uint64_t* signatures, RGB* colors, RayStats* stats) const;
  struct Surface;
  // ShadeBatch's stages: each hit's point, normals, pigment and ambient term (the
  // background for a miss); the lights' share; the mirror and refracted rays' share.
  template <Isa I>
  void SetUpSurfaces(const Ray* rays, const Hit* hits, int count, int depth, uint64_t* signatures,
                     Surface* surf, RGB* colors) const;
  RGB MeshPigment(const TriangleMesh& mesh, const Material& m, const Ray& ray, const Hit& hit,
                  RGB pigment) const;
  template <Isa I>
  void AddDirectLight(const Hit* hits, const SampleKey* keys, int count, int depth,
                      const Surface* surf, RGB* colors, RayStats* stats) const;
  // Transmittance of `count` shadow rays, in packets.
  template <Isa I>
  void TraceTransmittance(const Ray* rays, int count, const LeftTriangle* left, RGB* passed) const;
  // Ambient occlusion's sky light (scene.h's AmbientOcclusion).
  template <Isa I>
  void AddOcclusion(const Hit* hits, const SampleKey* keys, int count, int depth,
                    const Surface* surf, RGB* colors, RayStats* stats) const;
  template <Isa I>
  void FollowSpecular(const Hit* hits, const SampleKey* keys, int count, int depth,
                      const float* weights, const Surface* surf, uint64_t* signatures, RGB* colors,
                      RayStats* stats) const;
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

  const Scene& scene_;
  const Accel& accel_;
  const int max_depth_;
  const AmbientOcclusion occlusion_;  // the scene's, with --ao and --ao-distance
  const bool sampled_;  // an area light or ambient occlusion: rays carry their sample's key
  const float min_weight_;
  // Adaptive sampling (and --similar surface) also tells checker cells apart along the
  // path, such as those seen through glass; the other similarity tests' signatures stay as
  // they were.
  const bool cells_in_signatures_;
  std::vector<float> phong_floor_;  // by material: SpecularPowerFloor of its shininess
#ifdef ROWTRACE_RAY_LOG
  RayLog* log_ = nullptr;
#endif
};

}  // namespace rowtrace
