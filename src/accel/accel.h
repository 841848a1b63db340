// Ray queries against a scene: closest hit and shadow transmittance. The only door to
// Embree; nothing outside src/accel/ sees its types.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "accel/isa.h"
#include "core/color.h"
#include "core/ray.h"
#include "core/vec.h"
#include "scene/scene.h"

namespace rowtrace {

// Up to this many rays go to Embree as one packet.
constexpr int kPacketSize = 8;

// kAuto traces scenes of a few primitives without a hierarchy (FlatIntersector) and the rest
// with Embree's BVH; kEmbree and kFlat choose one whatever the scene (kFlat tests every
// primitive for every ray: only for comparisons).
enum class Intersector { kAuto, kEmbree, kFlat };

class Accel {
 public:
  // `build_threads` > 0 builds the BVH on that many threads; 0 on as many as TBB may use.
  // Both intersectors run in `isa` (the flat one's kernels; Embree's as its `isa=`).
  explicit Accel(const Scene& scene, Intersector intersector = Intersector::kAuto,
                 int build_threads = 0, Isa isa = ActiveIsa());
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  // Every query goes through Embree's 8-wide packet kernel, even for one ray, so that a
  // ray's answer never depends on which rays shared its packet or how many there were.
  bool Intersect(const Ray& ray, Hit* hit) const;
  // Closest hits of up to kPacketSize rays at once.
  void IntersectPacket(const Ray* rays, int count, Hit* hits) const;
  // Fraction of light that reaches the far end of the ray: 0 when an opaque object is in
  // the way, the product of the transmission colours of the transparent surfaces crossed
  // otherwise (straight through: shadows do not refract).
  RGB Transmittance(const Ray& ray) const;
  void TransmittancePacket(const Ray* rays, int count, RGB* out) const;

  const Scene& scene() const { return scene_; }
  uint32_t ObjectCount() const;

  std::string IntersectorName() const;  // "flat" or "embree"
  Isa isa() const { return isa_; }

  static std::string EmbreeVersion();

 private:
  struct Impl;
  const Scene& scene_;
  Isa isa_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rowtrace
