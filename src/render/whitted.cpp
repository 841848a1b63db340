#include "render/whitted.h"

#include <algorithm>

#include "render/isa_dispatch.h"
#include "render/specular_power.h"
#include "render/tachyon.h"

namespace rowtrace {

WhittedIntegrator::WhittedIntegrator(const Scene& scene, const Accel& accel,
                                     const RenderSettings& settings)
    : scene_(scene),
      accel_(accel),
      max_depth_(settings.max_depth),
      occlusion_(OcclusionOf(scene, settings)),
      sampled_(occlusion_.samples > 0 || std::any_of(scene.lights.begin(), scene.lights.end(),
                                                     [](const Light& l) { return l.Area(); })),
      min_weight_(settings.min_weight),
      cells_in_signatures_(settings.adaptive_max > 0 || settings.checker_cells_in_signatures) {
  for (const Material& m : scene.materials) phong_floor_.push_back(SpecularPowerFloor(m.shininess));
}

void WhittedIntegrator::TracePrimary(const Ray* rays, const SampleKey* keys, int count, Hit* hits,
                                     uint64_t* signatures, RGB* colors, RayStats* stats) const {
  ForIsa(accel_.isa(), [&](auto isa) {
    TracePrimaryBatch<decltype(isa)::value>(rays, keys, count, hits, signatures, colors, stats);
  });
}

// The colour of a mesh hit with vertex colours (which replace the material's) or a
// texture (MTL's map_Kd, times the colour). Built for the baseline ISA, so the same bits
// whichever ISA's shading calls it.
RGB WhittedIntegrator::MeshPigment(const TriangleMesh& mesh, const Material& m, const Ray& ray,
                                   const Hit& hit, RGB pigment) const {
  if (!mesh.colors.empty()) {
    const uint32_t* tri = &mesh.indices[3 * static_cast<size_t>(hit.primitive)];
    const float w = 1.0f - hit.u - hit.v;
    return mesh.colors[tri[0]] * w + mesh.colors[tri[1]] * hit.u + mesh.colors[tri[2]] * hit.v;
  }
  if (m.texture < 0 || mesh.texcoords.empty()) return pigment;
  const TexCoord t = TexCoordOnRay(mesh, hit.primitive, ray.org, ray.dir);
  return pigment * scene_.textures[static_cast<size_t>(m.texture)].ColorAt(t.u, t.v);
}

std::unique_ptr<Integrator> MakeIntegrator(const Scene& scene, const Accel& accel,
                                           const RenderSettings& settings) {
  if (scene.shading == ShadingModel::kTachyon)
    return std::make_unique<TachyonIntegrator>(scene, accel, settings);
  return std::make_unique<WhittedIntegrator>(scene, accel, settings);
}

}  // namespace rowtrace
