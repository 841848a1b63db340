// The intersector for scenes of a handful of primitives: every ray of a packet is tested
// against every primitive, eight lanes at a time. A hierarchy has nothing to cull there,
// and what a packet costs in Embree (entering the kernel, the traversal set-up, the
// callbacks of sphere points and transparent surfaces) is several times that test.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "accel/accel.h"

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

class FlatIntersector {
 public:
  // Whether a FlatIntersector beats Embree's BVH on this scene: its cost, counted in spheres (a
  // triangle costs two, a cone, solved in double one lane at a time, eight), is at most 16.
  // bench/flat_vs_bvh_bench measures where the two meet.
  static bool Suits(const Scene& scene);
  static constexpr size_t kMaxCost = 16;

  explicit FlatIntersector(const Scene& scene);

  // As Accel's packet queries, for up to kPacketSize rays.
  void IntersectPacket(const Ray* rays, int count, Hit* hits) const;
  void TransmittancePacket(const Ray* rays, int count, RGB* out) const;

 private:
  const Scene& scene_;
  // Spheres as arrays of their fields, the order the lane loops read them in.
  std::vector<float> cx_, cy_, cz_, radius_sq_;
  std::vector<uint8_t> sphere_inside_only_;
  std::vector<FlatTriangle> triangles_;
  // Clears the lanes of `ok` whose ray hits the triangle where it is cut away.
  template <typename Mask>
  void DropCutAway(const FlatTriangle& tri, const Ray* rays, int count, Mask* ok) const;
  uint32_t cone_base_, triangle_base_;  // hit codes: spheres, then cones, then triangles
};

}  // namespace rowtrace
