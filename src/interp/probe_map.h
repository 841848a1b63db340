// What the thin-object guard's probes through a part of the image can report, worked out
// from the objects' bounding boxes instead of casting them.
//
// The image is cut into tiles. For each tile, the cone of rays through it (grown by a pixel
// each way, far more than a ray's rounding and jitter) is tested against every object's
// box. A tile whose cone meets no box sees nothing: every probe in it misses. A tile whose
// cone meets a few boxes, each of one surface there (one material, and one checker cell
// over the whole part of the box inside the cone), knows every surface a probe in it can
// hit, and so every object: those surfaces' objects.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/hash_rng.h"
#include "render/camera.h"
#include "scene/scene.h"

namespace rowtrace {

// The surface key of ProbeHit for a hit of `object` with `material` and checker `parity`.
inline uint32_t SurfaceKey(uint32_t object, MaterialId material, int parity) {
  return static_cast<uint32_t>(Mix64((static_cast<uint64_t>(object) << 32) ^
                                     (static_cast<uint64_t>(material) << 1) ^
                                     static_cast<uint64_t>(parity)));
}

enum class Footprint {
  kUnknown,   // a probe may hit a surface not listed
  kAllMiss,   // every probe misses
  kSurfaces,  // every probe misses or hits one of the surfaces listed
};

class ProbeMap {
 public:
  static constexpr int kTile = 4;                 // pixels a side
  static constexpr int kTileKeys = 3;             // surfaces a tile lists at most
  static constexpr int kMaxKeys = 4 * kTileKeys;  // surfaces a footprint lists at most
  // Objects tested one by one; a scene with more is tested as one box.
  static constexpr size_t kMaxObjects = 256;

  ProbeMap(const Scene& scene, const CameraModel& camera, int width, int height);

  // What probes of pixels [x0, x1] x [y0, y1] report. For kSurfaces, `keys` (room for
  // kMaxKeys) receives the surfaces' keys, `*count` of them, without repeats.
  Footprint Probes(int x0, int y0, int x1, int y1, uint32_t* keys, int* count) const;

  // An object as the map sees it: its box, and its one material (none for a mesh of several
  // materials, or for the whole scene as one box).
  struct ObjectBox {
    Bounds3f box;
    uint32_t object = 0;
    bool one_material = false;
    MaterialId material = 0;
  };

  ~ProbeMap();

 private:
  static constexpr int kGroup = 4;  // tiles a side of a group, tried as one first
  struct Tile {
    Footprint kind = Footprint::kUnknown;
    uint8_t count = 0;
    uint32_t keys[kTileKeys] = {};
  };
  struct TileRect {
    int x0, y0, x1, y1;  // inclusive
  };
  struct MappedObject {
    ObjectBox box;
    TileRect tiles{0, 0, -1, -1};  // the tiles whose cones may meet it
    bool ball = false;             // a sphere, of this centre and radius
    Vec3f centre;
    float radius = 0;
  };
  // The tiles that may see box `b`: those its corners project into, when they all lie in
  // front of the eye (a box in front projects inside the hull of its corners); else all.
  TileRect TilesOf(const Bounds3f& b) const;
  Tile Classify(const TileRect& tiles) const;
  Tile Group(int gx, int gy) const;
  // What the map holds for tile (tx, ty) of group `group`.
  Tile InGroup(const Tile& group, int tx, int ty) const;
  // Tile (tx, ty), its row of groups built by the first thread that asks for it.
  Tile TileAt(int tx, int ty) const;
  void BuildGroupRow(int gy) const;
  enum : uint8_t { kUnbuilt, kBuilding, kBuilt };

  const Scene& scene_;
  CameraModel camera_;
  int tiles_x_, tiles_y_, groups_y_;
  std::vector<MappedObject> objects_;
  mutable std::vector<Tile> tiles_;  // tiles_y_ x tiles_x_
  std::unique_ptr<std::atomic<uint8_t>[]> group_state_;
};

}  // namespace rowtrace
