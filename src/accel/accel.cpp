#include "accel/accel.h"

#include <embree3/rtcore.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <vector>

#include "accel/embree_packets.h"
#include "accel/flat_intersector.h"
#include "accel/parallel.h"
#include "accel/shapes.h"
#include "core/check.h"
#include "core/error.h"

namespace rowtrace {

namespace {

enum class GeomKind { kSpheres, kCones, kMesh, kDiscs, kBoxes };

// What an Embree geometry stands for; Embree hands it back to the callbacks.
struct GeomInfo {
  GeomKind kind;
  const Scene* scene;
  uint32_t object_base = 0;           // object id of primitive 0 (spheres, cones)
  std::vector<uint32_t> scene_index;  // primitive -> index into scene.spheres / scene.cones
  uint32_t mesh = 0;                  // index into scene.meshes
  bool inside_only = false;
  bool cutout = false;              // a mesh some of whose materials have a cut-out
  const ClipRange* clip = nullptr;  // the clip group of every primitive, or none

  MaterialId MaterialOf(uint32_t prim) const {
    switch (kind) {
      case GeomKind::kSpheres:
        return scene->spheres[scene_index[prim]].material;
      case GeomKind::kCones:
        return scene->cones[scene_index[prim]].material;
      case GeomKind::kMesh:
        return scene->meshes[mesh].MaterialOf(prim);
      case GeomKind::kDiscs:
        return scene->discs[scene_index[prim]].material;
      case GeomKind::kBoxes:
        return scene->boxes[scene_index[prim]].material;
    }
    return 0;
  }
  uint32_t ObjectOf(uint32_t prim) const {
    return kind == GeomKind::kMesh ? object_base : scene_index[prim] + object_base;
  }
};

// `left` for a query, or null where none of its `count` rays leaves a triangle: only rays
// that do pay for the filter's calls.
const LeftTriangle* LeftOrNull(const LeftTriangle* left, int count) {
  if (left)
    for (int i = 0; i < count; ++i)
      if (left[i].object != kNoObject) return left;
  return nullptr;
}

// A closest-hit query's context: the triangle each lane's ray leaves, for the filters.
struct HitContext {
  RTCIntersectContext base;
  const LeftTriangle* left = nullptr;  // by ray id (the packet lane); null: none
};

// The shadow query's context: Embree passes it to the callbacks, which accumulate the
// transmission of the transparent surfaces the ray crosses.
struct ShadowContext {
  RTCIntersectContext base;
  const LeftTriangle* left = nullptr;
  // Per packet lane, indexed by the ray's id. Kept in double: the order in which Embree
  // reports the surfaces depends on the traversal, and the product must not.
  double transmittance[kPacketSize][3];
  void Reset() {
    for (auto& t : transmittance) t[0] = t[1] = t[2] = 1.0;
  }
};

// Build quality by primitive count (docs/benchmarks.md, "Loading big meshes"): the
// high-quality build (spatial splits) pays for itself on small and middling scenes; above
// kLowQualityBuildLimit the Morton-code build takes a quarter of the time of the medium one
// (3M triangles: 0.3-0.5 s against 1.3-2.2 s on two cores) and traced as fast in our runs.
constexpr size_t kHighQualityBuildLimit = 200000;
constexpr size_t kLowQualityBuildLimit = 500000;

// Returns true when the hit should stop the shadow ray (it is opaque enough); otherwise
// folds the surface's transmission into the context and lets the ray go on.
bool AbsorbShadowHit(const GeomInfo& info, uint32_t prim, unsigned lane, ShadowContext* ctx) {
  const Material& m = info.scene->materials[info.MaterialOf(prim)];
  if (!m.Transmissive()) return true;
  double* t = ctx->transmittance[lane];
  t[0] *= m.transmission.r;
  t[1] *= m.transmission.g;
  t[2] *= m.transmission.b;
  return std::max(t[0], std::max(t[1], t[2])) < kOpaqueEnough;
}

static_assert(offsetof(HitContext, left) == offsetof(ShadowContext, left),
              "the filters read either context's triangles left alike");

// Whether the hit of lane i is on the triangle its ray leaves (LeftTriangle). Each context
// begins with its RTCIntersectContext, so either kind is read as a HitContext here.
bool HitLeftTriangle(const GeomInfo& info, const RTCFilterFunctionNArguments* args, unsigned i) {
  const LeftTriangle* left = reinterpret_cast<const HitContext*>(args->context)->left;
  if (!left || info.kind != GeomKind::kMesh) return false;
  const LeftTriangle& l = left[RTCRayN_id(args->ray, args->N, i)];
  return l.object == info.object_base && l.primitive == RTCHitN_primID(args->hit, args->N, i);
}

// The context's filter, after the geometry's own: rays do not meet the triangle they leave.
void LeftTriangleFilter(const RTCFilterFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] == -1 && HitLeftTriangle(*info, args, i)) args->valid[i] = 0;
}

// Whether the hit of lane i lies where its triangle is cut away (scene.h's CutAway).
bool HitCutAway(const GeomInfo& info, const RTCFilterFunctionNArguments* args, unsigned i) {
  if (!info.cutout) return false;
  const Vec3f org(RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                  RTCRayN_org_z(args->ray, args->N, i));
  const Vec3f dir(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                  RTCRayN_dir_z(args->ray, args->N, i));
  return CutAway(*info.scene, info.scene->meshes[info.mesh], RTCHitN_primID(args->hit, args->N, i),
                 org, dir);
}

// Whether the hit of lane i lies where its clip group cuts the object away. A filter sees
// the hit's distance as the ray's tfar.
bool HitClipped(const GeomInfo& info, const RTCFilterFunctionNArguments* args, unsigned i) {
  if (!info.clip) return false;
  const float t = RTCRayN_tfar(args->ray, args->N, i);
  const Vec3f p(RTCRayN_org_x(args->ray, args->N, i) + t * RTCRayN_dir_x(args->ray, args->N, i),
                RTCRayN_org_y(args->ray, args->N, i) + t * RTCRayN_dir_y(args->ray, args->N, i),
                RTCRayN_org_z(args->ray, args->N, i) + t * RTCRayN_dir_z(args->ray, args->N, i));
  return info.scene->ClippedAway(*info.clip, p);
}

// Meshes with a cut-out or a clip group: closest-hit rays pass through where the surface
// is transparent or cut away.
void CutOutFilter(const RTCFilterFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i)
    if (args->valid[i] == -1 && (HitLeftTriangle(*info, args, i) || HitCutAway(*info, args, i) ||
                                 HitClipped(*info, args, i)))
      args->valid[i] = 0;
}

void OcclusionFilter(const RTCFilterFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  auto* ctx = reinterpret_cast<ShadowContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    // Before the transmission is taken: the geometry's filter runs before the context's.
    if (HitLeftTriangle(*info, args, i) || HitCutAway(*info, args, i)) {
      args->valid[i] = 0;
      continue;
    }
    if (info->inside_only) {
      const float ngx = RTCHitN_Ng_x(args->hit, args->N, i);
      const float ngy = RTCHitN_Ng_y(args->hit, args->N, i);
      const float ngz = RTCHitN_Ng_z(args->hit, args->N, i);
      const float dot = ngx * RTCRayN_dir_x(args->ray, args->N, i) +
                        ngy * RTCRayN_dir_y(args->ray, args->N, i) +
                        ngz * RTCRayN_dir_z(args->ray, args->N, i);
      if (dot < 0) {
        args->valid[i] = 0;
        continue;
      }
    }
    const uint32_t prim = RTCHitN_primID(args->hit, args->N, i);
    // Tachyon's rule: a clipped-away part of an opaque object casts no shadow, but one of a
    // transparent object still filters the light.
    if (HitClipped(*info, args, i) &&
        !info->scene->materials[info->MaterialOf(prim)].Transmissive()) {
      args->valid[i] = 0;
      continue;
    }
    if (!AbsorbShadowHit(*info, prim, RTCRayN_id(args->ray, args->N, i), ctx)) args->valid[i] = 0;
  }
}

// Spheres seen from inside only, or clipped: a hit seen from outside, or cut away, does
// not count.
void SphereFilter(const RTCFilterFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    if (info->inside_only) {
      const float dot = RTCHitN_Ng_x(args->hit, args->N, i) * RTCRayN_dir_x(args->ray, args->N, i) +
                        RTCHitN_Ng_y(args->hit, args->N, i) * RTCRayN_dir_y(args->ray, args->N, i) +
                        RTCHitN_Ng_z(args->hit, args->N, i) * RTCRayN_dir_z(args->ray, args->N, i);
      if (dot < 0) {
        args->valid[i] = 0;
        continue;
      }
    }
    if (HitClipped(*info, args, i)) args->valid[i] = 0;
  }
}

// ---- cones, discs and boxes as Embree user geometry ----

const Cone& ShapeOf(const GeomInfo& info, uint32_t prim, const Cone*) {
  return info.scene->cones[info.scene_index[prim]];
}
const Disc& ShapeOf(const GeomInfo& info, uint32_t prim, const Disc*) {
  return info.scene->discs[info.scene_index[prim]];
}
const Box& ShapeOf(const GeomInfo& info, uint32_t prim, const Box*) {
  return info.scene->boxes[info.scene_index[prim]];
}
bool IntersectShape(const Cone& c, const Vec3f& o, const Vec3f& d, float tn, float tf, float* t,
                    Vec3f* n) {
  return IntersectCone(c, o, d, tn, tf, t, n);
}
bool IntersectShape(const Disc& c, const Vec3f& o, const Vec3f& d, float tn, float tf, float* t,
                    Vec3f* n) {
  return IntersectDisc(c, o, d, tn, tf, t, n);
}
bool IntersectShape(const Box& c, const Vec3f& o, const Vec3f& d, float tn, float tf, float* t,
                    Vec3f* n) {
  return IntersectBox(c, o, d, tn, tf, t, n);
}
// How often a straight ray can cross the shape: each crossing of a transparent one filters
// a shadow ray's light.
int Crossings(const Cone*) { return 2; }
int Crossings(const Disc*) { return 1; }
int Crossings(const Box*) { return 2; }

void ShapeBounds(const Cone& c, Vec3f* lo, Vec3f* hi) {
  const float r = std::max(c.base_radius, c.apex_radius);
  *lo = Min(c.base, c.apex) - Vec3f(r, r, r);
  *hi = Max(c.base, c.apex) + Vec3f(r, r, r);
}
void ShapeBounds(const Disc& d, Vec3f* lo, Vec3f* hi) {
  const Bounds3f b = DiscBounds(d);
  *lo = b.lo;
  *hi = b.hi;
}
void ShapeBounds(const Box& b, Vec3f* lo, Vec3f* hi) {
  *lo = b.min;
  *hi = b.max;
}

template <typename Shape>
void UserBounds(const RTCBoundsFunctionArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  Vec3f lo, hi;
  ShapeBounds(ShapeOf(*info, args->primID, static_cast<const Shape*>(nullptr)), &lo, &hi);
  *args->bounds_o = RTCBounds{lo.x, lo.y, lo.z, 0, hi.x, hi.y, hi.z, 0};
}

template <typename Shape>
void UserIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  const Shape& c = ShapeOf(*info, args->primID, static_cast<const Shape*>(nullptr));
  RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3f org(RTCRayN_org_x(rays, args->N, i), RTCRayN_org_y(rays, args->N, i),
                    RTCRayN_org_z(rays, args->N, i));
    const Vec3f dir(RTCRayN_dir_x(rays, args->N, i), RTCRayN_dir_y(rays, args->N, i),
                    RTCRayN_dir_z(rays, args->N, i));
    float t = 0, tnear = RTCRayN_tnear(rays, args->N, i);
    Vec3f n;
    bool hit = false;
    // The first crossing its clip group keeps.
    for (int crossing = 0; crossing < Crossings(static_cast<const Shape*>(nullptr)); ++crossing) {
      if (!IntersectShape(c, org, dir, tnear, RTCRayN_tfar(rays, args->N, i), &t, &n)) break;
      if (!info->clip || !info->scene->ClippedAway(*info->clip, org + dir * t)) {
        hit = true;
        break;
      }
      tnear = std::nextafter(t, INFINITY);
    }
    if (!hit) continue;
    RTCRayN_tfar(rays, args->N, i) = t;
    RTCHitN_Ng_x(hits, args->N, i) = n.x;
    RTCHitN_Ng_y(hits, args->N, i) = n.y;
    RTCHitN_Ng_z(hits, args->N, i) = n.z;
    RTCHitN_u(hits, args->N, i) = 0;
    RTCHitN_v(hits, args->N, i) = 0;
    RTCHitN_primID(hits, args->N, i) = args->primID;
    RTCHitN_geomID(hits, args->N, i) = args->geomID;
    RTCHitN_instID(hits, args->N, i, 0) = args->context->instID[0];
  }
}

template <typename Shape>
void UserOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  const Shape& c = ShapeOf(*info, args->primID, static_cast<const Shape*>(nullptr));
  auto* ctx = reinterpret_cast<ShadowContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3f org(RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                    RTCRayN_org_z(args->ray, args->N, i));
    const Vec3f dir(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                    RTCRayN_dir_z(args->ray, args->N, i));
    float tnear = RTCRayN_tnear(args->ray, args->N, i);
    const float tfar = RTCRayN_tfar(args->ray, args->N, i);
    for (int crossing = 0; crossing < Crossings(static_cast<const Shape*>(nullptr)); ++crossing) {
      float t;
      Vec3f n;
      if (!IntersectShape(c, org, dir, tnear, tfar, &t, &n)) break;
      tnear = std::nextafter(t, INFINITY);
      // As OcclusionFilter: clipped away, an opaque part casts no shadow.
      if (info->clip && info->scene->ClippedAway(*info->clip, org + dir * t) &&
          !info->scene->materials[info->MaterialOf(args->primID)].Transmissive())
        continue;
      if (AbsorbShadowHit(*info, args->primID, RTCRayN_id(args->ray, args->N, i), ctx)) {
        RTCRayN_tfar(args->ray, args->N, i) = -INFINITY;
        break;
      }
    }
  }
}

void ErrorCallback(void*, RTCError code, const char* message) {
  std::fprintf(stderr, "warning: embree: %s (error %d)\n", message ? message : "", code);
}

}  // namespace

namespace {

// Some of a scene's primitives, by index into its arrays.
struct Selection {
  std::vector<uint32_t> spheres, cones, meshes, discs, boxes;

  static Selection All(const Scene& scene) {
    Selection all;
    for (uint32_t i = 0; i < scene.spheres.size(); ++i) all.spheres.push_back(i);
    for (uint32_t i = 0; i < scene.cones.size(); ++i) all.cones.push_back(i);
    for (uint32_t i = 0; i < scene.meshes.size(); ++i) all.meshes.push_back(i);
    for (uint32_t i = 0; i < scene.discs.size(); ++i) all.discs.push_back(i);
    for (uint32_t i = 0; i < scene.boxes.size(); ++i) all.boxes.push_back(i);
    return all;
  }
  size_t Primitives(const Scene& scene) const {
    size_t n = spheres.size() + cones.size() + discs.size() + boxes.size();
    for (uint32_t mi : meshes) n += scene.meshes[mi].TriangleCount();
    return n;
  }
};

// A selection split by clip group (Scene::ClipOf), so that each geometry has one: the
// unclipped primitives first, then each clip range's.
std::vector<std::pair<const ClipRange*, Selection>> SplitByClip(const Scene& scene,
                                                                const Selection& selection) {
  if (scene.clip_ranges.empty()) return {{nullptr, selection}};
  std::vector<std::pair<const ClipRange*, Selection>> parts(scene.clip_ranges.size() + 1);
  parts[0].first = nullptr;
  for (size_t k = 0; k < scene.clip_ranges.size(); ++k) parts[k + 1].first = &scene.clip_ranges[k];
  auto part = [&](uint32_t object) -> Selection& {
    const ClipRange* clip = scene.ClipOf(object);
    return parts[clip ? static_cast<size_t>(clip - scene.clip_ranges.data()) + 1 : 0].second;
  };
  for (uint32_t i : selection.spheres) part(i).spheres.push_back(i);
  for (uint32_t i : selection.cones) part(scene.FirstConeObject() + i).cones.push_back(i);
  for (uint32_t i : selection.meshes) part(scene.FirstMeshObject() + i).meshes.push_back(i);
  for (uint32_t i : selection.discs) part(scene.FirstDiscObject() + i).discs.push_back(i);
  for (uint32_t i : selection.boxes) part(scene.FirstBoxObject() + i).boxes.push_back(i);
  return parts;
}

RTCBuildQuality QualityFor(size_t primitives) {
  return primitives <= kHighQualityBuildLimit  ? RTC_BUILD_QUALITY_HIGH
         : primitives <= kLowQualityBuildLimit ? RTC_BUILD_QUALITY_MEDIUM
                                               : RTC_BUILD_QUALITY_LOW;
}

RTCDevice NewDevice(Isa isa) {
  RTCDevice device = rtcNewDevice((std::string("verbose=0,isa=") + IsaName(isa)).c_str());
  if (!device) throw RuntimeFailure("embree: cannot create a device");
  rtcSetDeviceErrorFunction(device, ErrorCallback, nullptr);
  return device;
}

void CheckDevice(RTCDevice device) {
  if (rtcGetDeviceError(device) != RTC_ERROR_NONE)
    throw RuntimeFailure("embree: building the acceleration structure failed");
}

// One Embree scene of some of a scene's primitives, and what each of its geometries stands
// for. Immutable once built.
class GeometrySet {
 public:
  GeometrySet() = default;
  GeometrySet(const GeometrySet&) = delete;
  GeometrySet& operator=(const GeometrySet&) = delete;
  ~GeometrySet() { Clear(); }

  void Build(RTCDevice device, const Scene& scene, const Selection& selection, int build_threads) {
    device_ = device;
    scene_ = rtcNewScene(device);
    const RTCBuildQuality quality = QualityFor(selection.Primitives(scene));
    rtcSetSceneBuildQuality(scene_, quality);
    // Big scenes are laid out compactly (triangles by index, not copied into the leaves):
    // less memory and fewer pages to fault in, to the same pixels (docs/bench/decisions.md).
    // Every scene takes the context's filter, by which rays pass the triangle they leave.
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION |
                                 (quality == RTC_BUILD_QUALITY_LOW ? RTC_SCENE_FLAG_COMPACT
                                                                   : RTC_SCENE_FLAG_NONE));
    for (const auto& [clip, part] : SplitByClip(scene, selection)) {
      AttachSpheres(scene, part.spheres, clip);
      if (!part.cones.empty())
        AttachShapes<Cone>(scene, part.cones, GeomKind::kCones, scene.FirstConeObject(), clip);
      if (!part.discs.empty())
        AttachShapes<Disc>(scene, part.discs, GeomKind::kDiscs, scene.FirstDiscObject(), clip);
      if (!part.boxes.empty())
        AttachShapes<Box>(scene, part.boxes, GeomKind::kBoxes, scene.FirstBoxObject(), clip);
      for (uint32_t mi : part.meshes) AttachMesh(scene, mi, quality, clip);
    }
    // Embree's builders run on the pool's threads, as many as the committing thread's arena
    // has.
    RunWithThreads(build_threads, [&] { rtcCommitScene(scene_); });
    CheckDevice(device);
  }
  void Clear() {
    if (scene_) rtcReleaseScene(scene_);
    scene_ = nullptr;
    geoms_.clear();
  }

  RTCScene scene() const { return scene_; }
  bool empty() const { return geoms_.empty(); }
  const GeomInfo& info(unsigned geom_id) const { return *geoms_[geom_id]; }

 private:
  void Attach(RTCGeometry g, std::unique_ptr<GeomInfo> info) {
    rtcSetGeometryUserData(g, info.get());
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene_, g);
    rtcReleaseGeometry(g);
    if (id >= geoms_.size()) geoms_.resize(id + 1);
    geoms_[id] = std::move(info);
  }

  // Spheres: Embree's native sphere points, in up to four geometries by visibility rule
  // and by whether they let light through: only those need callbacks on shadow rays.
  void AttachSpheres(const Scene& scene, const std::vector<uint32_t>& which,
                     const ClipRange* clip) {
    for (int group = 0; group < 4; ++group) {
      const bool inside = group & 1, transmissive = group & 2;
      auto info = std::make_unique<GeomInfo>();
      info->kind = GeomKind::kSpheres;
      info->scene = &scene;
      info->object_base = 0;
      info->inside_only = inside;
      info->clip = clip;
      for (uint32_t i : which) {
        const Sphere& sp = scene.spheres[i];
        if (sp.inside_only == inside && scene.materials[sp.material].Transmissive() == transmissive)
          info->scene_index.push_back(i);
      }
      if (info->scene_index.empty()) continue;
      RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_SPHERE_POINT);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0,
                                                            RTC_FORMAT_FLOAT4, 4 * sizeof(float),
                                                            info->scene_index.size()));
      for (size_t k = 0; k < info->scene_index.size(); ++k) {
        const Sphere& sp = scene.spheres[info->scene_index[k]];
        v[4 * k + 0] = sp.center.x;
        v[4 * k + 1] = sp.center.y;
        v[4 * k + 2] = sp.center.z;
        v[4 * k + 3] = sp.radius;
      }
      if (inside || clip) rtcSetGeometryIntersectFilterFunction(g, SphereFilter);
      if (inside || transmissive || clip) rtcSetGeometryOccludedFilterFunction(g, OcclusionFilter);
      Attach(g, std::move(info));
    }
  }

  // Open cones and cylinders, discs, boxes: one user geometry of each.
  template <typename Shape>
  void AttachShapes(const Scene& scene, const std::vector<uint32_t>& which, GeomKind kind,
                    uint32_t object_base, const ClipRange* clip) {
    auto info = std::make_unique<GeomInfo>();
    info->kind = kind;
    info->clip = clip;
    info->scene = &scene;
    info->object_base = object_base;
    info->scene_index = which;
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(which.size()));
    rtcSetGeometryBoundsFunction(g, UserBounds<Shape>, info.get());
    rtcSetGeometryIntersectFunction(g, UserIntersect<Shape>);
    rtcSetGeometryOccludedFunction(g, UserOccluded<Shape>);
    Attach(g, std::move(info));
  }

  void AttachMesh(const Scene& scene, uint32_t mi, RTCBuildQuality quality, const ClipRange* clip) {
    const TriangleMesh& mesh = scene.meshes[mi];
    if (mesh.TriangleCount() == 0) return;
    auto info = std::make_unique<GeomInfo>();
    info->kind = GeomKind::kMesh;
    info->scene = &scene;
    info->object_base = scene.FirstMeshObject() + mi;
    info->mesh = mi;
    RTCGeometry g = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    // A low-quality scene is two-level: each mesh's own BVH is what the Morton build makes.
    if (quality == RTC_BUILD_QUALITY_LOW) rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_LOW);
    // Embree reads vertices with 16-byte loads: its own buffer carries the padding.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.positions.size()));
    for (size_t k = 0; k < mesh.positions.size(); ++k) {
      v[3 * k + 0] = mesh.positions[k].x;
      v[3 * k + 1] = mesh.positions[k].y;
      v[3 * k + 2] = mesh.positions[k].z;
    }
    auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), mesh.TriangleCount()));
    std::copy(mesh.indices.begin(), mesh.indices.end(), idx);
    bool transmissive = false, cutout = false;
    auto note = [&](MaterialId id) {
      transmissive |= scene.materials[id].Transmissive();
      cutout |= scene.materials[id].cutout >= 0 && !mesh.texcoords.empty();
    };
    if (mesh.face_materials.empty()) {
      note(mesh.material);
    } else {
      for (MaterialId id : mesh.face_materials) note(id);
    }
    info->cutout = cutout;
    info->clip = clip;
    if (cutout || clip) rtcSetGeometryIntersectFilterFunction(g, CutOutFilter);
    if (transmissive || cutout || clip) rtcSetGeometryOccludedFilterFunction(g, OcclusionFilter);
    Attach(g, std::move(info));
  }

  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  std::vector<std::unique_ptr<GeomInfo>> geoms_;  // indexed by Embree geometry id
};

}  // namespace

// What the frames of a sequence share in kInstances mode: sets[0] holds what no track
// moves, sets[k] for k > 0 the primitives of animated object object_of[k], in the
// coordinates the base scene gives them. Built once, then only read.
struct AccelParts {
  RTCDevice device = nullptr;
  std::vector<std::unique_ptr<GeometrySet>> sets;
  std::vector<int> object_of;  // -1 for sets[0]

  AccelParts() = default;
  AccelParts(const AccelParts&) = delete;
  AccelParts& operator=(const AccelParts&) = delete;
  ~AccelParts() {
    sets.clear();
    if (device) rtcReleaseDevice(device);
  }
};

struct Accel::Impl {
  RTCDevice device = nullptr;  // owned by a plain build
  GeometrySet own;             // a plain build's geometries
  // A frame's top level of instances, and for each instance (by its geometry id) the set
  // it places and the linear part of its transform, row-major.
  std::shared_ptr<const AccelParts> parts;
  RTCScene top = nullptr;
  std::vector<const GeometrySet*> instance_set;
  std::vector<std::array<float, 9>> instance_linear;
  std::unique_ptr<FlatIntersector> flat;  // instead of Embree, for tiny scenes
  const EmbreePackets* packets = nullptr;
  // Discs too wide to bound (Tachyon's planes), unclipped, met outside Embree: in its BVH
  // such a disc's box holds everything, and every ray would call back into it.
  std::vector<uint32_t> far_discs;

  ~Impl() {
    if (top) rtcReleaseScene(top);
    own.Clear();
    if (device) rtcReleaseDevice(device);
  }

  RTCScene root() const { return top ? top : own.scene(); }

  const GeomInfo& InfoOf(unsigned inst_id, unsigned geom_id) const {
    return inst_id == RTC_INVALID_GEOMETRY_ID ? own.info(geom_id)
                                              : instance_set[inst_id]->info(geom_id);
  }

  // Embree reports an instanced hit's normal in the object's coordinates. The transforms
  // are a uniform scale times a rotation, so the linear part itself carries normals to the
  // world, up to length.
  Vec3f WorldNormal(unsigned inst_id, const Vec3f& n) const {
    if (inst_id == RTC_INVALID_GEOMETRY_ID) return n;
    const std::array<float, 9>& m = instance_linear[inst_id];
    return Vec3f(m[0] * n.x + m[1] * n.y + m[2] * n.z, m[3] * n.x + m[4] * n.y + m[5] * n.z,
                 m[6] * n.x + m[7] * n.y + m[8] * n.z);
  }

  void AddInstance(const GeometrySet& set, const Transform& t) {
    float xfm[12];
    std::array<float, 9> linear;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) {
        xfm[4 * r + c] = static_cast<float>(t.m[r][c]);
        if (c < 3) linear[3 * r + c] = xfm[4 * r + c];
      }
    RTCGeometry g = rtcNewGeometry(parts->device, RTC_GEOMETRY_TYPE_INSTANCE);
    rtcSetGeometryInstancedScene(g, set.scene());
    rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_ROW_MAJOR, xfm);
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(top, g);
    rtcReleaseGeometry(g);
    if (id >= instance_set.size()) {
      instance_set.resize(id + 1, nullptr);
      instance_linear.resize(id + 1);
    }
    instance_set[id] = &set;
    instance_linear[id] = linear;
  }
};

const EmbreePackets& EmbreePacketsFor(Isa isa) {
  switch (isa) {
    case Isa::kSse42:
      return kEmbreePacketsSse42;
    case Isa::kAvx2:
      return kEmbreePacketsAvx2;
    case Isa::kAvx512:
      return kEmbreePacketsAvx512;
  }
  return kEmbreePacketsSse42;
}

Accel::Accel(const Scene& scene, Intersector intersector, int build_threads, Isa isa)
    : scene_(scene), isa_(isa), impl_(std::make_unique<Impl>()) {
  // Discs, boxes and clip groups are Embree's alone, even where the flat intersector is
  // asked for.
  const bool flat_can = scene.discs.empty() && scene.boxes.empty() && scene.clip_ranges.empty();
  if ((intersector == Intersector::kFlat && flat_can) ||
      (intersector == Intersector::kAuto && FlatIntersector::Suits(scene))) {
    impl_->flat = std::make_unique<FlatIntersector>(scene, isa);
    return;
  }
  // Embree's ISA changes its hits (docs/bench/decisions.md, "ISA"): every rank of a job
  // must run the same one.
  impl_->packets = &EmbreePacketsFor(isa);
  impl_->device = NewDevice(isa);
  Selection selection = Selection::All(scene);
  std::erase_if(selection.discs, [&](uint32_t i) {
    const bool far = scene.discs[i].outer >= kFarDisc && !scene.ClipOf(scene.FirstDiscObject() + i);
    if (far) impl_->far_discs.push_back(i);
    return far;
  });
  impl_->own.Build(impl_->device, scene, selection, build_threads);
}

Accel::Accel(const Scene& scene, std::shared_ptr<const AccelParts> parts,
             const std::vector<Transform>& object_transforms, Isa isa)
    : scene_(scene), isa_(isa), impl_(std::make_unique<Impl>()) {
  impl_->packets = &EmbreePacketsFor(isa);
  impl_->parts = std::move(parts);
  const AccelParts& p = *impl_->parts;
  impl_->top = rtcNewScene(p.device);
  rtcSetSceneFlags(impl_->top, RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  for (size_t k = 0; k < p.sets.size(); ++k) {
    if (p.sets[k]->empty()) continue;
    const int object = p.object_of[k];
    impl_->AddInstance(*p.sets[k], object < 0 ? Transform::Identity()
                                              : object_transforms[static_cast<size_t>(object)]);
  }
  // A few instances: Embree builds their hierarchy on this thread.
  rtcCommitScene(impl_->top);
  CheckDevice(p.device);
}

Accel::~Accel() = default;

uint32_t Accel::ObjectCount() const { return scene_.ObjectCount(); }

bool Accel::Intersect(const Ray& ray, Hit* hit) const {
  IntersectPacket(&ray, 1, hit);
  return hit->valid();
}

void Accel::IntersectPacket(const Ray* rays, int count, Hit* hits, const LeftTriangle* left) const {
  DCHECK_LE(count, kPacketSize);
  if (impl_->flat) {
    impl_->flat->IntersectPacket(rays, count, hits, left);
    return;
  }
  HitContext ctx;
  rtcInitIntersectContext(&ctx.base);
  // Embree's mode for coherent packets pays even for reflected rays; shadow packets gain
  // nothing from it (docs/bench/decisions.md).
  ctx.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  ctx.left = LeftOrNull(left, count);
  if (ctx.left) ctx.base.filter = LeftTriangleFilter;
  alignas(32) int valid[8];
  alignas(32) RTCRayHit8 rh;
  impl_->packets->ray_hit8(rays, count, valid, &rh);
  rtcIntersect8(valid, impl_->root(), &ctx.base, &rh);
  for (int i = 0; i < count; ++i) {
    Hit& hit = hits[i];
    if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      hit = Hit{};
      continue;
    }
    const unsigned inst = rh.hit.instID[0][i];
    const GeomInfo& info = impl_->InfoOf(inst, rh.hit.geomID[i]);
    hit.t = rh.ray.tfar[i];
    hit.object = info.ObjectOf(rh.hit.primID[i]);
    hit.primitive = info.kind == GeomKind::kMesh ? rh.hit.primID[i] : 0;
    hit.material = info.MaterialOf(rh.hit.primID[i]);
    hit.u = rh.hit.u[i];
    hit.v = rh.hit.v[i];
    hit.geometric_normal =
        impl_->WorldNormal(inst, Vec3f(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]));
    if (info.kind == GeomKind::kSpheres) RefineSphereHit(scene_.spheres[hit.object], rays[i], &hit);
  }
  for (uint32_t di : impl_->far_discs) {
    const Disc& d = scene_.discs[di];
    for (int i = 0; i < count; ++i) {
      float t;
      Vec3f n;
      // Nearer than what Embree found, as Embree would have taken it.
      if (!IntersectDisc(d, rays[i].org, rays[i].dir, rays[i].tnear,
                         hits[i].valid() ? hits[i].t : rays[i].tfar, &t, &n))
        continue;
      hits[i] = Hit{};
      hits[i].t = t;
      hits[i].object = scene_.FirstDiscObject() + di;
      hits[i].material = d.material;
      hits[i].geometric_normal = n;
    }
  }
}

RGB Accel::Transmittance(const Ray& ray) const {
  RGB out;
  TransmittancePacket(&ray, 1, &out);
  return out;
}

void Accel::TransmittancePacket(const Ray* rays, int count, RGB* out,
                                const LeftTriangle* left) const {
  DCHECK_LE(count, kPacketSize);
  if (impl_->flat) {
    impl_->flat->TransmittancePacket(rays, count, out, left);
    return;
  }
  ShadowContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.Reset();
  ctx.left = LeftOrNull(left, count);
  if (ctx.left) ctx.base.filter = LeftTriangleFilter;
  alignas(32) int valid[8];
  alignas(32) RTCRay8 r;
  impl_->packets->ray8(rays, count, valid, &r);
  rtcOccluded8(valid, impl_->root(), &ctx.base, &r);
  for (uint32_t di : impl_->far_discs) {
    const Disc& d = scene_.discs[di];
    const Material& m = scene_.materials[d.material];
    for (int i = 0; i < count; ++i) {
      float t;
      Vec3f n;
      if (r.tfar[i] == -INFINITY ||
          !IntersectDisc(d, rays[i].org, rays[i].dir, rays[i].tnear, rays[i].tfar, &t, &n))
        continue;
      // As AbsorbShadowHit.
      double* tr = ctx.transmittance[i];
      if (m.Transmissive()) {
        tr[0] *= m.transmission.r;
        tr[1] *= m.transmission.g;
        tr[2] *= m.transmission.b;
      }
      if (!m.Transmissive() || std::max(tr[0], std::max(tr[1], tr[2])) < kOpaqueEnough)
        r.tfar[i] = -INFINITY;
    }
  }
  for (int i = 0; i < count; ++i) {
    if (r.tfar[i] == -INFINITY) {
      out[i] = RGB(0);
    } else {
      const double* t = ctx.transmittance[i];
      out[i] = RGB(static_cast<float>(t[0]), static_cast<float>(t[1]), static_cast<float>(t[2]));
    }
  }
}

std::string Accel::IntersectorName() const { return impl_->flat ? "flat" : "embree"; }

std::string Accel::EmbreeVersion() { return RTC_VERSION_STRING; }

namespace {

// Which animated objects some track moves.
std::vector<bool> MovingObjects(const Animation& animation) {
  std::vector<bool> moving(animation.objects.size(), false);
  for (const Track& t : animation.tracks)
    if (t.target >= TrackTarget::kTranslate && t.index >= 0 &&
        static_cast<size_t>(t.index) < moving.size())
      moving[static_cast<size_t>(t.index)] = true;
  return moving;
}

// The base scene's primitives split by what moves them: [0] the still ones, then one
// selection per moving object, whose index `objects` receives. Empty when the objects'
// spans overlap (a primitive moved by two transforms cannot sit in one instance) or lie
// outside the scene.
std::vector<Selection> SplitByMotion(const Scene& base, const Animation& animation,
                                     std::vector<int>* objects) {
  const std::vector<bool> moving = MovingObjects(animation);
  std::vector<int> sphere_of(base.spheres.size(), -1), cone_of(base.cones.size(), -1),
      mesh_of(base.meshes.size(), -1);
  auto claim = [](std::vector<int>* owner, uint32_t begin, uint32_t end, int o) {
    if (begin > end || end > owner->size()) return false;  // SceneAtFrame refuses it
    for (uint32_t i = begin; i < end; ++i) {
      if ((*owner)[i] >= 0) return false;
      (*owner)[i] = o;
    }
    return true;
  };
  std::vector<Selection> out(1);
  objects->assign(1, -1);
  for (size_t o = 0; o < animation.objects.size(); ++o) {
    if (!moving[o]) continue;
    const ObjectSpan& span = animation.objects[o];
    const int part = static_cast<int>(out.size());
    if (!claim(&sphere_of, span.sphere_begin, span.sphere_end, part) ||
        !claim(&cone_of, span.cone_begin, span.cone_end, part) ||
        !claim(&mesh_of, span.mesh_begin, span.mesh_end, part))
      return {};
    out.emplace_back();
    objects->push_back(static_cast<int>(o));
  }
  auto sort = [](const std::vector<int>& owner, std::vector<Selection>* parts,
                 std::vector<uint32_t> Selection::*field) {
    for (uint32_t i = 0; i < owner.size(); ++i)
      ((*parts)[static_cast<size_t>(std::max(owner[i], 0))].*field).push_back(i);
  };
  sort(sphere_of, &out, &Selection::spheres);
  sort(cone_of, &out, &Selection::cones);
  sort(mesh_of, &out, &Selection::meshes);
  // No track moves a disc or a box (only Tachyon's scenes have them): they stay still.
  out[0].discs = Selection::All(base).discs;
  out[0].boxes = Selection::All(base).boxes;
  return out;
}

}  // namespace

FrameAccels::FrameAccels(const Scene& base, const Animation& animation, Intersector intersector,
                         int build_threads, Isa isa)
    : animation_(animation), intersector_(intersector), build_threads_(build_threads), isa_(isa) {
  if (intersector == Intersector::kFlat ||
      (intersector == Intersector::kAuto && FlatIntersector::Suits(base)))
    return;  // kRebuild: the flat intersector's set-up is a copy of a few primitives
  if (!MovesObjects(animation)) {
    mode_ = Mode::kShared;
    shared_ = std::make_shared<const Accel>(base, intersector, build_threads, isa);
    return;
  }
  std::vector<int> objects;
  const std::vector<Selection> split = SplitByMotion(base, animation, &objects);
  if (split.empty()) return;  // kRebuild
  auto parts = std::make_shared<AccelParts>();
  parts->device = NewDevice(isa);
  parts->object_of = objects;
  for (const Selection& selection : split) {
    parts->sets.push_back(std::make_unique<GeometrySet>());
    parts->sets.back()->Build(parts->device, base, selection, build_threads);
  }
  parts_ = std::move(parts);
  mode_ = Mode::kInstances;
}

FrameAccels::~FrameAccels() = default;

std::shared_ptr<const Accel> FrameAccels::ForFrame(const Scene& scene, int frame) const {
  switch (mode_) {
    case Mode::kShared:
      return shared_;
    case Mode::kInstances:
      return std::shared_ptr<const Accel>(
          new Accel(scene, parts_, ObjectTransformsAtFrame(animation_, frame), isa_));
    case Mode::kRebuild:
      break;
  }
  return std::make_shared<const Accel>(scene, intersector_, build_threads_, isa_);
}

const char* FrameAccels::ModeName(Mode mode) {
  switch (mode) {
    case Mode::kShared:
      return "shared";
    case Mode::kInstances:
      return "instances";
    case Mode::kRebuild:
      break;
  }
  return "rebuild";
}

}  // namespace rowtrace
