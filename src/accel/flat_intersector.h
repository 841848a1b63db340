// The intersector for scenes of a handful of primitives: every ray of a packet is tested
// against every primitive, eight lanes at a time. A hierarchy has nothing to cull there,
// and what a packet costs in Embree (entering the kernel, the traversal set-up, the
// callbacks of sphere points and transparent surfaces) is several times that test.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "accel/accel.h"
#include "accel/isa.h"

namespace rowtrace {

struct FlatTriangle {
  Vec3f v0;
  Vec3f ng;  // (v1 - v0) x (v2 - v0), as Embree reports it
  // The edges opposite v0, v1, v2, end points in a fixed order, and the sign that orders
  // them as the triangle's winding does.
  Vec3f edge_from[3], edge_to[3];
  float edge_sign[3];
  uint32_t object, primitive;
  MaterialId material;
  uint32_t mesh;
  bool cutout;  // its material cuts it out where a texture is transparent (CutAway)
};

// The scene as the packet kernels read it.
struct FlatScene {
  const Scene* scene = nullptr;
  // Spheres as arrays of their fields, the order the lane loops read them in.
  std::vector<float> cx, cy, cz, radius_sq;
  std::vector<uint8_t> sphere_inside_only;
  std::vector<FlatTriangle> triangles;
  uint32_t cone_base = 0, triangle_base = 0;  // hit codes: spheres, then cones, then triangles
};

// The packet queries, compiled once per ISA (flat_kernels_*.cpp). All give the same bits:
// they are built without contracting a * b + c into fused multiply-adds, which SSE4.2 lacks.
struct FlatKernels {
  void (*intersect)(const FlatScene& flat, const Ray* rays, int count, Hit* hits,
                    const LeftTriangle* left);
  void (*transmittance)(const FlatScene& flat, const Ray* rays, int count, RGB* out,
                        const LeftTriangle* left);
};
extern const FlatKernels kFlatKernelsSse42, kFlatKernelsAvx2, kFlatKernelsAvx512;
const FlatKernels& FlatKernelsFor(Isa isa);

class FlatIntersector {
 public:
  // Whether a FlatIntersector beats Embree's BVH on this scene: its cost, counted in spheres (a
  // triangle costs two, a cone, solved in double one lane at a time, eight), is at most 16.
  // bench/flat_vs_bvh_bench measures where the two meet.
  static bool Suits(const Scene& scene);
  static constexpr size_t kMaxCost = 16;

  // `isa` must be one the CPU runs (ChooseIsa checks it).
  explicit FlatIntersector(const Scene& scene, Isa isa = ActiveIsa());

  // As Accel's packet queries, for up to kPacketSize rays.
  void IntersectPacket(const Ray* rays, int count, Hit* hits,
                       const LeftTriangle* left = nullptr) const {
    kernels_.intersect(flat_, rays, count, hits, left);
  }
  void TransmittancePacket(const Ray* rays, int count, RGB* out,
                           const LeftTriangle* left = nullptr) const {
    kernels_.transmittance(flat_, rays, count, out, left);
  }

 private:
  FlatScene flat_;
  const FlatKernels& kernels_;
};

}  // namespace rowtrace
