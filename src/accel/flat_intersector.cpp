#include "accel/flat_intersector.h"

namespace rowtrace {

const FlatKernels& FlatKernelsFor(Isa isa) {
  switch (isa) {
    case Isa::kSse42:
      return kFlatKernelsSse42;
    case Isa::kAvx2:
      return kFlatKernelsAvx2;
    case Isa::kAvx512:
      return kFlatKernelsAvx512;
  }
  return kFlatKernelsSse42;
}

bool FlatIntersector::Suits(const Scene& scene) {
  // Discs, boxes and clip groups are Embree's alone.
  return scene.discs.empty() && scene.boxes.empty() && scene.clip_ranges.empty() &&
         scene.spheres.size() + 2 * scene.TriangleCount() + 8 * scene.cones.size() <= kMaxCost;
}

FlatIntersector::FlatIntersector(const Scene& scene, Isa isa) : kernels_(FlatKernelsFor(isa)) {
  flat_.scene = &scene;
  for (const Sphere& s : scene.spheres) {
    flat_.cx.push_back(s.center.x);
    flat_.cy.push_back(s.center.y);
    flat_.cz.push_back(s.center.z);
    flat_.radius_sq.push_back(s.radius * s.radius);
    flat_.sphere_inside_only.push_back(s.inside_only ? 1 : 0);
  }
  flat_.cone_base = scene.FirstConeObject();
  flat_.triangle_base = scene.FirstMeshObject();
  const uint32_t mesh_base = flat_.triangle_base;
  for (uint32_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const TriangleMesh& mesh = scene.meshes[mi];
    for (uint32_t k = 0; k < mesh.TriangleCount(); ++k) {
      const Vec3f& a = mesh.positions[mesh.indices[3 * k]];
      const Vec3f& b = mesh.positions[mesh.indices[3 * k + 1]];
      const Vec3f& c = mesh.positions[mesh.indices[3 * k + 2]];
      FlatTriangle tri{};
      tri.v0 = a;
      tri.ng = Cross(b - a, c - a);
      tri.object = mesh_base + mi;
      tri.primitive = k;
      tri.material = mesh.MaterialOf(k);
      tri.mesh = mi;
      tri.cutout = scene.materials[tri.material].cutout >= 0 && !mesh.texcoords.empty();
      // Edges b-c, c-a, a-b (the weights of a, b, c), each taken in the lexicographic order
      // of its end points.
      const Vec3f from[3] = {b, c, a}, to[3] = {c, a, b};
      for (int e = 0; e < 3; ++e) {
        const Vec3f& p = from[e];
        const Vec3f& q = to[e];
        const bool swap = q.x != p.x ? q.x < p.x : q.y != p.y ? q.y < p.y : q.z < p.z;
        tri.edge_from[e] = swap ? q : p;
        tri.edge_to[e] = swap ? p : q;
        tri.edge_sign[e] = swap ? -1.0f : 1.0f;
      }
      flat_.triangles.push_back(tri);
    }
  }
}

}  // namespace rowtrace
