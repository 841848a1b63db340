// Ray queries against a scene: closest hit and shadow transmittance. The only door to
// Embree; nothing outside src/accel/ sees its types.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "accel/isa.h"
#include "core/color.h"
#include "core/ray.h"
#include "core/transform.h"
#include "core/vec.h"
#include "scene/animation.h"
#include "scene/scene.h"

namespace rowtrace {

// Up to this many rays go to Embree as one packet.
constexpr int kPacketSize = 8;

// kAuto traces scenes of a few primitives without a hierarchy (FlatIntersector) and the rest
// with Embree's BVH; kEmbree and kFlat choose one whatever the scene (kFlat tests every
// primitive for every ray: only for comparisons).
enum class Intersector { kAuto, kEmbree, kFlat };

struct AccelParts;  // bottom-level structures shared by the frames of a sequence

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
  // Closest hits of up to kPacketSize rays at once. `left`, when given, names for each ray
  // the triangle it leaves, which it does not meet (LeftTriangle).
  void IntersectPacket(const Ray* rays, int count, Hit* hits,
                       const LeftTriangle* left = nullptr) const;
  // Fraction of light that reaches the far end of the ray: 0 when an opaque object is in
  // the way, the product of the transmission colours of the transparent surfaces crossed
  // otherwise (straight through: shadows do not refract).
  RGB Transmittance(const Ray& ray) const;
  void TransmittancePacket(const Ray* rays, int count, RGB* out,
                           const LeftTriangle* left = nullptr) const;

  const Scene& scene() const { return scene_; }
  uint32_t ObjectCount() const;

  std::string IntersectorName() const;  // "flat" or "embree"
  Isa isa() const { return isa_; }

  static std::string EmbreeVersion();

 private:
  friend class FrameAccels;
  // A frame's top level: one instance of each of `parts`' structures, object k's moved
  // by `object_transforms[k]`. `scene` is the frame's, for what shading reads at a hit.
  Accel(const Scene& scene, std::shared_ptr<const AccelParts> parts,
        const std::vector<Transform>& object_transforms, Isa isa);

  struct Impl;
  const Scene& scene_;
  Isa isa_;
  std::unique_ptr<Impl> impl_;
};

// The acceleration structures of an animated scene's frames. Each frame's is a pure function
// of the base scene, the animation and the frame number, never of the frames made before,
// so that a frame in a sequence is the frame rendered alone. By the scene:
// - kRebuild: scenes the flat intersector takes; each frame builds its own (microseconds);
// - kShared: nothing but the camera and lights moves; one structure serves every frame;
// - kInstances: Embree structures built once, one for each moving object in its
//   coordinates as loaded and one for the rest; a frame makes only a top level of instances
//   placed by that frame's transforms.
// Construction builds what the frames share; it is immutable afterwards, and ForFrame may
// be called from several threads at once.
class FrameAccels {
 public:
  enum class Mode { kRebuild, kShared, kInstances };

  // `base` and `animation` must outlive this object and every Accel it gives.
  FrameAccels(const Scene& base, const Animation& animation,
              Intersector intersector = Intersector::kAuto, int build_threads = 0,
              Isa isa = ActiveIsa());
  ~FrameAccels();
  FrameAccels(const FrameAccels&) = delete;
  FrameAccels& operator=(const FrameAccels&) = delete;

  // `scene` is SceneAtFrame(base, animation, frame) and must outlive the result; the
  // renderer reads it, not the base, at the hits.
  std::shared_ptr<const Accel> ForFrame(const Scene& scene, int frame) const;

  Mode mode() const { return mode_; }
  static const char* ModeName(Mode mode);  // "rebuild", "shared" or "instances"

 private:
  const Animation& animation_;
  Intersector intersector_;
  int build_threads_;
  Isa isa_;
  Mode mode_ = Mode::kRebuild;
  std::shared_ptr<const Accel> shared_;      // kShared
  std::shared_ptr<const AccelParts> parts_;  // kInstances
};

}  // namespace rowtrace
