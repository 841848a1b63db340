#include "interp/probe_map.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace rowtrace {

namespace {

// A ray's jitter keeps it inside its pixel. The cones reach this much further, which covers
// rounding in a ray's direction and in a hit point (the angle it stands for is thousands of
// times the rounding of a float), so an object's own box need not be grown.
constexpr float kMargin = 1.0f / 16;

Bounds3f Ball(const Vec3f& c, float r) {
  r = std::abs(r);
  Bounds3f b;
  b.Extend(c - Vec3f(r, r, r));
  b.Extend(c + Vec3f(r, r, r));
  return b;
}

std::vector<ProbeMap::ObjectBox> ObjectBoxes(const Scene& scene) {
  if (scene.ObjectCount() > ProbeMap::kMaxObjects) return {{scene.Bounds(), 0, false, 0}};
  std::vector<ProbeMap::ObjectBox> boxes;
  uint32_t id = 0;
  for (const Sphere& s : scene.spheres)
    boxes.push_back({Ball(s.center, s.radius), id++, true, s.material});
  for (const Cone& c : scene.cones) {
    Bounds3f b = Ball(c.base, c.base_radius);
    b.Extend(Ball(c.apex, c.apex_radius));
    boxes.push_back({b, id++, true, c.material});
  }
  for (const TriangleMesh& m : scene.meshes) {
    Bounds3f b;
    for (const Vec3f& p : m.positions) b.Extend(p);
    const bool one = std::all_of(m.face_materials.begin(), m.face_materials.end(),
                                 [&](MaterialId f) { return f == m.face_materials[0]; });
    boxes.push_back({b, id++, one, m.face_materials.empty() ? m.material : m.face_materials[0]});
  }
  for (const Disc& d : scene.discs) boxes.push_back({DiscBounds(d), id++, true, d.material});
  for (const Box& x : scene.boxes) {
    Bounds3f b;
    b.Extend(x.min);
    b.Extend(x.max);
    boxes.push_back({b, id++, true, x.material});
  }
  return boxes;
}

// The cone of rays from the eye through four directions, and its four side planes (unit
// normals, inward). The cone is narrower than a half-space, so the half-spaces meet in the cone.
struct Cone4 {
  Vec3f eye;
  std::array<Vec3f, 4> dir, n;

  bool OutsideASide(const Bounds3f& b) const {
    const Vec3f c = b.Center() - eye, h = b.Diagonal() * 0.5f;
    for (const Vec3f& p : n) {
      const float reach = std::abs(p.x) * h.x + std::abs(p.y) * h.y + std::abs(p.z) * h.z;
      if (Dot(p, c) + reach < 0) return true;
    }
    return false;
  }

  // Whether the cone may meet the ball of centre c and radius r: false when it lies wholly
  // outside a side plane.
  bool MayMeetBall(const Vec3f& c, float r) const {
    for (const Vec3f& p : n)
      if (Dot(p, c - eye) < -r) return false;
    return true;
  }

  static void SetAxis(Vec3f* v, int a, float value) {
    (a == 0 ? v->x : a == 1 ? v->y : v->z) = value;
  }

  // Whether the cone meets box `b`, and where: `part` gets a box holding the part of `b`
  // inside the cone, when one is found. Along an axis where the eye lies outside b's slab,
  // rays that all head away from it never meet it; rays that all head into it meet the
  // slab within the hull of their eight crossings of the slab's two planes.
  enum Meet { kNo, kPart, kSomewhere };
  Meet Meets(const Bounds3f& b, Bounds3f* part) const {
    if (b.Empty() || OutsideASide(b)) return kNo;
    for (int a = 0; a < 3; ++a) {
      const float e = eye[a], lo = b.lo[a], hi = b.hi[a];
      if (e >= lo && e <= hi) continue;
      const float toward = e < lo ? 1.0f : -1.0f;
      int heading_in = 0;
      for (const Vec3f& d : dir) heading_in += d[a] * toward > 0;
      if (heading_in == 0) return kNo;
      if (heading_in < 4) continue;
      Bounds3f hull;
      for (const Vec3f& d : dir)
        for (float plane : {lo, hi}) hull.Extend(eye + d * ((plane - e) / d[a]));
      part->lo = Max(hull.lo, b.lo);
      part->hi = Min(hull.hi, b.hi);
      // On axis a the hull spans the slab, whatever the rounding of the crossings says.
      SetAxis(&part->lo, a, lo);
      SetAxis(&part->hi, a, hi);
      return part->Empty() ? kNo : kPart;
    }
    return kSomewhere;
  }
};

Cone4 FilmCone(const CameraModel& camera, float fx0, float fy0, float fx1, float fy1) {
  const Ray r[4] = {camera.GenerateRay(fx0, fy0), camera.GenerateRay(fx1, fy0),
                    camera.GenerateRay(fx1, fy1), camera.GenerateRay(fx0, fy1)};
  const Vec3f mid = camera.GenerateRay(0.5f * (fx0 + fx1), 0.5f * (fy0 + fy1)).dir;
  Cone4 c;
  c.eye = r[0].org;
  for (int k = 0; k < 4; ++k) c.dir[k] = r[k].dir;
  for (int k = 0; k < 4; ++k) {
    const Vec3f n = Normalize(Cross(c.dir[k], c.dir[(k + 1) % 4]));
    c.n[k] = Dot(n, mid) < 0 ? -n : n;
  }
  return c;
}

// The checker colour over all of `b` as Pigment::CellAt picks it, or -1 where `b` may hold
// more than one cell. `b` is grown on each axis by more than the rounding in a hit point
// seen from `eye` (eye + dir * t, in floats): 1e-5 of the magnitudes involved, which is
// less than CheckerCell's bias of 1e-4 cells for a floor at y = 0 seen from a few units.
int OneParity(const Pigment& pigment, const Bounds3f& b, const Vec3f& eye) {
  if (!pigment.checker_other) return 0;
  constexpr float kBias = 1e-4f;  // CheckerCell's
  const float inv = 1.0f / pigment.cell;
  long long sum = 0;
  for (int a = 0; a < 3; ++a) {
    const float lo = b.lo[a], hi = b.hi[a], e = eye[a];
    const float pad = 1e-5f * (std::abs(e) + std::max(std::abs(lo), std::abs(hi)) +
                               std::max(std::abs(lo - e), std::abs(hi - e)));
    const float c0 = std::floor((lo - pad) * inv + kBias),
                c1 = std::floor((hi + pad) * inv + kBias);
    if (c0 != c1) return -1;
    sum += static_cast<long long>(c0);
  }
  return static_cast<int>(sum & 1);
}

}  // namespace

ProbeMap::TileRect ProbeMap::TilesOf(const Bounds3f& b) const {
  const TileRect all{0, 0, tiles_x_ - 1, tiles_y_ - 1};
  if (b.Empty()) return {0, 0, -1, -1};
  float lo_x = INFINITY, lo_y = INFINITY, hi_x = -INFINITY, hi_y = -INFINITY;
  for (int k = 0; k < 8; ++k) {
    const Vec3f p((k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z);
    float fx, fy;
    if (!camera_.Project(p, &fx, &fy)) return all;
    lo_x = std::min(lo_x, fx), hi_x = std::max(hi_x, fx);
    lo_y = std::min(lo_y, fy), hi_y = std::max(hi_y, fy);
  }
  const auto tile = [](float f, int n) {
    return static_cast<int>(std::clamp(std::floor(f / kTile), -1.0f, static_cast<float>(n)));
  };
  return {std::max(0, tile(lo_x - 1, tiles_x_)), std::max(0, tile(lo_y - 1, tiles_y_)),
          std::min(tiles_x_ - 1, tile(hi_x + 1, tiles_x_)),
          std::min(tiles_y_ - 1, tile(hi_y + 1, tiles_y_))};
}

ProbeMap::ProbeMap(const Scene& scene, const CameraModel& camera, int width, int height)
    : scene_(scene),
      camera_(camera),
      tiles_x_((width + kTile - 1) / kTile),
      tiles_y_((height + kTile - 1) / kTile),
      groups_y_((tiles_y_ + kGroup - 1) / kGroup),
      group_state_(new std::atomic<uint8_t>[static_cast<size_t>(groups_y_)]) {
  for (const ObjectBox& o : ObjectBoxes(scene)) {
    MappedObject m;
    m.box = o;
    m.tiles = TilesOf(o.box);
    if (scene.ObjectCount() <= kMaxObjects && o.object < scene.FirstConeObject()) {
      const Sphere& s = scene.spheres[o.object];
      m.ball = true, m.centre = s.center, m.radius = std::abs(s.radius);
    }
    objects_.push_back(m);
  }
  tiles_.resize(static_cast<size_t>(tiles_x_) * tiles_y_);
  for (int gy = 0; gy < groups_y_; ++gy) group_state_[gy].store(kUnbuilt);
}

ProbeMap::~ProbeMap() = default;

// What the cone through tiles [t.x0, t.x1] x [t.y0, t.y1] can see.
ProbeMap::Tile ProbeMap::Classify(const TileRect& t) const {
  const Cone4 cone = FilmCone(camera_, static_cast<float>(t.x0 * kTile) - kMargin,
                              static_cast<float>(t.y0 * kTile) - kMargin,
                              static_cast<float>((t.x1 + 1) * kTile) + kMargin,
                              static_cast<float>((t.y1 + 1) * kTile) + kMargin);
  Tile tile;
  tile.kind = Footprint::kAllMiss;
  for (const MappedObject& m : objects_) {
    if (t.x1 < m.tiles.x0 || t.x0 > m.tiles.x1 || t.y1 < m.tiles.y0 || t.y0 > m.tiles.y1) continue;
    const ObjectBox& o = m.box;
    if (m.ball && !cone.MayMeetBall(m.centre, m.radius)) continue;
    Bounds3f part;
    const Cone4::Meet meet = cone.Meets(o.box, &part);
    if (meet == Cone4::kNo) continue;
    const int parity = o.one_material && meet == Cone4::kPart
                           ? OneParity(scene_.materials[o.material].pigment, part, cone.eye)
                           : -1;
    if (parity < 0 || tile.count == kTileKeys) return Tile{};
    tile.kind = Footprint::kSurfaces;
    tile.keys[tile.count++] = SurfaceKey(o.object, o.material, parity);
  }
  return tile;
}

// A group of kGroup x kGroup tiles that its cone shows to be all sky, or all one surface,
// is that for each of its tiles too (a tile of it may list a surface it cannot see, which
// only costs probes); the rest are worked out tile by tile.
ProbeMap::Tile ProbeMap::Group(int gx, int gy) const {
  const int x0 = gx * kGroup, y0 = gy * kGroup;
  return Classify(
      {x0, y0, std::min(tiles_x_, x0 + kGroup) - 1, std::min(tiles_y_, y0 + kGroup) - 1});
}

ProbeMap::Tile ProbeMap::InGroup(const Tile& group, int tx, int ty) const {
  const bool one = group.kind == Footprint::kAllMiss || group.count == 1;
  return one ? group : Classify({tx, ty, tx, ty});
}

void ProbeMap::BuildGroupRow(int gy) const {
  for (int gx = 0; gx * kGroup < tiles_x_; ++gx) {
    const Tile group = Group(gx, gy);
    for (int ty = gy * kGroup; ty < std::min(tiles_y_, (gy + 1) * kGroup); ++ty)
      for (int tx = gx * kGroup; tx < std::min(tiles_x_, (gx + 1) * kGroup); ++tx)
        tiles_[static_cast<size_t>(ty) * tiles_x_ + tx] = InGroup(group, tx, ty);
  }
}

ProbeMap::Tile ProbeMap::TileAt(int tx, int ty) const {
  std::atomic<uint8_t>& state = group_state_[ty / kGroup];
  if (state.load(std::memory_order_acquire) != kBuilt) {
    uint8_t unbuilt = kUnbuilt;
    if (!state.compare_exchange_strong(unbuilt, kBuilding, std::memory_order_acq_rel))
      // Another thread is building the row: work out what it will store here, rather
      // than wait.
      return InGroup(Group(tx / kGroup, ty / kGroup), tx, ty);
    BuildGroupRow(ty / kGroup);
    state.store(kBuilt, std::memory_order_release);
  }
  return tiles_[static_cast<size_t>(ty) * tiles_x_ + tx];
}

Footprint ProbeMap::Probes(int x0, int y0, int x1, int y1, uint32_t* keys, int* count) const {
  *count = 0;
  Footprint kind = Footprint::kAllMiss;
  const int tx1 = std::min(x1 / kTile, tiles_x_ - 1), ty1 = std::min(y1 / kTile, tiles_y_ - 1);
  for (int ty = std::max(0, y0 / kTile); ty <= ty1; ++ty)
    for (int tx = std::max(0, x0 / kTile); tx <= tx1; ++tx) {
      const Tile t = TileAt(tx, ty);
      if (t.kind == Footprint::kUnknown) return Footprint::kUnknown;
      for (int i = 0; i < t.count; ++i) {
        if (std::find(keys, keys + *count, t.keys[i]) != keys + *count) continue;
        if (*count == kMaxKeys) return Footprint::kUnknown;
        keys[(*count)++] = t.keys[i];
        kind = Footprint::kSurfaces;
      }
    }
  return kind;
}

}  // namespace rowtrace
