#include "accel/accel.h"

#include <embree3/rtcore.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "core/error.h"

namespace rowtrace {

namespace {

enum class GeomKind { kSpheres, kCones, kMesh };

// What an Embree geometry stands for; Embree hands it back to the callbacks.
struct GeomInfo {
  GeomKind kind;
  const Scene* scene;
  uint32_t object_base = 0;        // object id of primitive 0 (spheres, cones)
  std::vector<uint32_t> scene_index;  // primitive -> index into scene.spheres / scene.cones
  uint32_t mesh = 0;               // index into scene.meshes
  bool inside_only = false;

  MaterialId MaterialOf(uint32_t prim) const {
    switch (kind) {
      case GeomKind::kSpheres: return scene->spheres[scene_index[prim]].material;
      case GeomKind::kCones: return scene->cones[scene_index[prim]].material;
      case GeomKind::kMesh: return scene->meshes[mesh].MaterialOf(prim);
    }
    return 0;
  }
  uint32_t ObjectOf(uint32_t prim) const {
    return kind == GeomKind::kMesh ? object_base : scene_index[prim] + object_base;
  }
};

// The shadow query's context: Embree passes it to the callbacks, which accumulate the
// transmission of the transparent surfaces the ray crosses.
struct ShadowContext {
  RTCIntersectContext base;
  // Per packet lane, indexed by the ray's id. Kept in double: the order in which Embree
  // reports the surfaces depends on the traversal, and the product must not.
  double transmittance[kPacketSize][3];
  void Reset() {
    for (auto& t : transmittance) t[0] = t[1] = t[2] = 1.0;
  }
};

constexpr float kOpaqueEnough = 1e-4f;
constexpr size_t kHighQualityBuildLimit = 200000;  // below this transmittance, a shadow is total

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

void OcclusionFilter(const RTCFilterFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  auto* ctx = reinterpret_cast<ShadowContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    if (info->inside_only) {
      const float ngx = RTCHitN_Ng_x(args->hit, args->N, i);
      const float ngy = RTCHitN_Ng_y(args->hit, args->N, i);
      const float ngz = RTCHitN_Ng_z(args->hit, args->N, i);
      const float dot = ngx * RTCRayN_dir_x(args->ray, args->N, i) +
                        ngy * RTCRayN_dir_y(args->ray, args->N, i) +
                        ngz * RTCRayN_dir_z(args->ray, args->N, i);
      if (dot < 0) { args->valid[i] = 0; continue; }
    }
    if (!AbsorbShadowHit(*info, RTCHitN_primID(args->hit, args->N, i), RTCRayN_id(args->ray, args->N, i), ctx))
      args->valid[i] = 0;
  }
}

// Inside-only spheres: a hit seen from outside does not count.
void InsideOnlyFilter(const RTCFilterFunctionNArguments* args) {
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const float dot = RTCHitN_Ng_x(args->hit, args->N, i) * RTCRayN_dir_x(args->ray, args->N, i) +
                      RTCHitN_Ng_y(args->hit, args->N, i) * RTCRayN_dir_y(args->ray, args->N, i) +
                      RTCHitN_Ng_z(args->hit, args->N, i) * RTCRayN_dir_z(args->ray, args->N, i);
    if (dot < 0) args->valid[i] = 0;
  }
}

// ---- open cones and cylinders as Embree user geometry ----

void ConeBounds(const RTCBoundsFunctionArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  const Cone& c = info->scene->cones[info->scene_index[args->primID]];
  const float r = std::max(c.base_radius, c.apex_radius);
  const Vec3f lo = Min(c.base, c.apex) - Vec3f(r, r, r);
  const Vec3f hi = Max(c.base, c.apex) + Vec3f(r, r, r);
  *args->bounds_o = RTCBounds{lo.x, lo.y, lo.z, 0, hi.x, hi.y, hi.z, 0};
}

// Nearest t in (tnear, tfar) where the ray meets the cone's side between its two ends, in
// double precision (cones are few; thin ones are where float would fail). Writes the
// outward normal, flipped inward for an inside-only cone, which rejects hits from outside.
bool IntersectCone(const Cone& c, const Vec3f& org, const Vec3f& dir, float tnear, float tfar,
                   float* t_out, Vec3f* n_out) {
  const double ax = c.apex.x - c.base.x, ay = c.apex.y - c.base.y, az = c.apex.z - c.base.z;
  const double h = std::sqrt(ax * ax + ay * ay + az * az);
  const double wx = ax / h, wy = ay / h, wz = az / h;
  const double k = (static_cast<double>(c.apex_radius) - c.base_radius) / h;
  const double ox = org.x - c.base.x, oy = org.y - c.base.y, oz = org.z - c.base.z;
  const double s0 = ox * wx + oy * wy + oz * wz;
  const double sd = dir.x * wx + dir.y * wy + dir.z * wz;
  const double p0x = ox - s0 * wx, p0y = oy - s0 * wy, p0z = oz - s0 * wz;
  const double pdx = dir.x - sd * wx, pdy = dir.y - sd * wy, pdz = dir.z - sd * wz;
  const double r0 = c.base_radius + k * s0;
  const double a = pdx * pdx + pdy * pdy + pdz * pdz - k * k * sd * sd;
  const double b = p0x * pdx + p0y * pdy + p0z * pdz - r0 * k * sd;
  const double cc = p0x * p0x + p0y * p0y + p0z * p0z - r0 * r0;
  double roots[2];
  int nroots = 0;
  if (std::abs(a) < 1e-300) {
    if (std::abs(b) < 1e-300) return false;
    roots[nroots++] = -cc / (2 * b);
  } else {
    const double disc = b * b - a * cc;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    // Numerically stable pair of roots.
    const double q = b > 0 ? -(b + sq) : -(b - sq);
    double t1 = q / a, t2 = q != 0 ? cc / q : t1;
    if (t1 > t2) std::swap(t1, t2);
    roots[nroots++] = t1;
    roots[nroots++] = t2;
  }
  for (int i = 0; i < nroots; ++i) {
    const double t = roots[i];
    if (!(t > tnear && t < tfar)) continue;
    const double s = s0 + t * sd;
    if (s < 0 || s > h) continue;
    const double px = p0x + t * pdx, py = p0y + t * pdy, pz = p0z + t * pdz;
    const double radius = c.base_radius + k * s;
    Vec3f n(static_cast<float>(px - radius * k * wx), static_cast<float>(py - radius * k * wy),
            static_cast<float>(pz - radius * k * wz));
    if (c.inside_only) {
      if (Dot(n, dir) < 0) continue;
      n = -n;
    }
    *t_out = static_cast<float>(t);
    *n_out = n;
    return true;
  }
  return false;
}

void ConeIntersect(const RTCIntersectFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  const Cone& c = info->scene->cones[info->scene_index[args->primID]];
  RTCRayN* rays = RTCRayHitN_RayN(args->rayhit, args->N);
  RTCHitN* hits = RTCRayHitN_HitN(args->rayhit, args->N);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3f org(RTCRayN_org_x(rays, args->N, i), RTCRayN_org_y(rays, args->N, i),
                    RTCRayN_org_z(rays, args->N, i));
    const Vec3f dir(RTCRayN_dir_x(rays, args->N, i), RTCRayN_dir_y(rays, args->N, i),
                    RTCRayN_dir_z(rays, args->N, i));
    float t;
    Vec3f n;
    if (!IntersectCone(c, org, dir, RTCRayN_tnear(rays, args->N, i),
                       RTCRayN_tfar(rays, args->N, i), &t, &n))
      continue;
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

void ConeOccluded(const RTCOccludedFunctionNArguments* args) {
  const auto* info = static_cast<const GeomInfo*>(args->geometryUserPtr);
  const Cone& c = info->scene->cones[info->scene_index[args->primID]];
  auto* ctx = reinterpret_cast<ShadowContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    const Vec3f org(RTCRayN_org_x(args->ray, args->N, i), RTCRayN_org_y(args->ray, args->N, i),
                    RTCRayN_org_z(args->ray, args->N, i));
    const Vec3f dir(RTCRayN_dir_x(args->ray, args->N, i), RTCRayN_dir_y(args->ray, args->N, i),
                    RTCRayN_dir_z(args->ray, args->N, i));
    float tnear = RTCRayN_tnear(args->ray, args->N, i);
    const float tfar = RTCRayN_tfar(args->ray, args->N, i);
    // A cone can be crossed twice; each crossing of a transparent one filters the light.
    for (int crossing = 0; crossing < 2; ++crossing) {
      float t;
      Vec3f n;
      if (!IntersectCone(c, org, dir, tnear, tfar, &t, &n)) break;
      if (AbsorbShadowHit(*info, args->primID, RTCRayN_id(args->ray, args->N, i), ctx)) {
        RTCRayN_tfar(args->ray, args->N, i) = -INFINITY;
        break;
      }
      tnear = std::nextafter(t, INFINITY);
    }
  }
}

void ErrorCallback(void*, RTCError code, const char* message) {
  std::fprintf(stderr, "warning: embree: %s (error %d)\n", message ? message : "", code);
}

}  // namespace

struct Accel::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<std::unique_ptr<GeomInfo>> geoms;  // indexed by Embree geometry id

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  GeomInfo* Attach(RTCGeometry g, std::unique_ptr<GeomInfo> info) {
    rtcSetGeometryUserData(g, info.get());
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    if (id >= geoms.size()) geoms.resize(id + 1);
    geoms[id] = std::move(info);
    return geoms[id].get();
  }
};

Accel::Accel(const Scene& scene) : scene_(scene), impl_(std::make_unique<Impl>()) {
  impl_->device = rtcNewDevice("verbose=0");
  if (!impl_->device) throw RuntimeFailure("embree: cannot create a device");
  rtcSetDeviceErrorFunction(impl_->device, ErrorCallback, nullptr);
  impl_->scene = rtcNewScene(impl_->device);
  // The high-quality build (spatial splits) pays for itself on small and middling scenes;
  // on a million triangles it takes seconds for little gain in tracing.
  const size_t primitives = scene.spheres.size() + scene.cones.size() + scene.TriangleCount();
  rtcSetSceneBuildQuality(impl_->scene, primitives <= kHighQualityBuildLimit ? RTC_BUILD_QUALITY_HIGH
                                                                             : RTC_BUILD_QUALITY_MEDIUM);

  const uint32_t sphere_base = 0;
  const uint32_t cone_base = static_cast<uint32_t>(scene.spheres.size());
  const uint32_t mesh_base = cone_base + static_cast<uint32_t>(scene.cones.size());

  // Spheres: Embree's native sphere points, in up to four geometries by visibility rule
  // and by whether they let light through: only those need callbacks on shadow rays.
  for (int group = 0; group < 4; ++group) {
    const bool inside = group & 1, transmissive = group & 2;
    auto info = std::make_unique<GeomInfo>();
    info->kind = GeomKind::kSpheres;
    info->scene = &scene;
    info->object_base = sphere_base;
    info->inside_only = inside;
    for (uint32_t i = 0; i < scene.spheres.size(); ++i) {
      const Sphere& sp = scene.spheres[i];
      if (sp.inside_only == inside && scene.materials[sp.material].Transmissive() == transmissive)
        info->scene_index.push_back(i);
    }
    if (info->scene_index.empty()) continue;
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), info->scene_index.size()));
    for (size_t k = 0; k < info->scene_index.size(); ++k) {
      const Sphere& sp = scene.spheres[info->scene_index[k]];
      v[4 * k + 0] = sp.center.x;
      v[4 * k + 1] = sp.center.y;
      v[4 * k + 2] = sp.center.z;
      v[4 * k + 3] = sp.radius;
    }
    if (inside) rtcSetGeometryIntersectFilterFunction(g, InsideOnlyFilter);
    if (inside || transmissive) rtcSetGeometryOccludedFilterFunction(g, OcclusionFilter);
    impl_->Attach(g, std::move(info));
  }

  if (!scene.cones.empty()) {
    auto info = std::make_unique<GeomInfo>();
    info->kind = GeomKind::kCones;
    info->scene = &scene;
    info->object_base = cone_base;
    for (uint32_t i = 0; i < scene.cones.size(); ++i) info->scene_index.push_back(i);
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(scene.cones.size()));
    rtcSetGeometryBoundsFunction(g, ConeBounds, info.get());
    rtcSetGeometryIntersectFunction(g, ConeIntersect);
    rtcSetGeometryOccludedFunction(g, ConeOccluded);
    impl_->Attach(g, std::move(info));
  }

  for (uint32_t mi = 0; mi < scene.meshes.size(); ++mi) {
    const TriangleMesh& mesh = scene.meshes[mi];
    if (mesh.TriangleCount() == 0) continue;
    auto info = std::make_unique<GeomInfo>();
    info->kind = GeomKind::kMesh;
    info->scene = &scene;
    info->object_base = mesh_base + mi;
    info->mesh = mi;
    RTCGeometry g = rtcNewGeometry(impl_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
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
    bool transmissive = false;
    if (mesh.face_materials.empty()) {
      transmissive = scene.materials[mesh.material].Transmissive();
    } else {
      for (MaterialId id : mesh.face_materials) transmissive |= scene.materials[id].Transmissive();
    }
    if (transmissive) rtcSetGeometryOccludedFilterFunction(g, OcclusionFilter);
    impl_->Attach(g, std::move(info));
  }
  rtcCommitScene(impl_->scene);
  if (rtcGetDeviceError(impl_->device) != RTC_ERROR_NONE)
    throw RuntimeFailure("embree: building the acceleration structure failed");
}

Accel::~Accel() = default;

uint32_t Accel::ObjectCount() const {
  return static_cast<uint32_t>(scene_.spheres.size() + scene_.cones.size() + scene_.meshes.size());
}

namespace {

// Embree's float sphere test loses the radius against the distance when the ray starts far
// away (|org - centre|^2 swamps r^2). The hit it reports is near the true root; one double
// precision solve puts the point back on the surface.
void RefineSphereHit(const Sphere& s, const Ray& ray, Hit* hit) {
  const Vec3f rel = ray.org - s.center;
  // Within a hundred radii, float keeps r^2 to better than 1e-3 of itself: enough.
  if (Dot(rel, rel) < 1e4f * s.radius * s.radius) return;
  const double ox = ray.org.x - s.center.x, oy = ray.org.y - s.center.y, oz = ray.org.z - s.center.z;
  const double dx = ray.dir.x, dy = ray.dir.y, dz = ray.dir.z;
  const double a = dx * dx + dy * dy + dz * dz;
  const double b = ox * dx + oy * dy + oz * dz;
  // Distance from the centre to the ray's line, squared, computed without cancellation.
  const double px = ox - b / a * dx, py = oy - b / a * dy, pz = oz - b / a * dz;
  const double r = s.radius;
  const double h = r * r - (px * px + py * py + pz * pz);
  if (h < 0) return;  // grazing: keep Embree's answer
  const double half = std::sqrt(h * a) / a;
  const double t_mid = -b / a;
  const double t1 = t_mid - half, t2 = t_mid + half;
  const double t = std::abs(t1 - hit->t) <= std::abs(t2 - hit->t) ? t1 : t2;
  if (t > ray.tnear && t < ray.tfar) hit->t = static_cast<float>(t);
}

}  // namespace

bool Accel::Intersect(const Ray& ray, Hit* hit) const {
  IntersectPacket(&ray, 1, hit);
  return hit->valid();
}

void Accel::IntersectPacket(const Ray* rays, int count, Hit* hits) const {
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  alignas(32) int valid[8];
  alignas(32) RTCRayHit8 rh;
  for (int i = 0; i < 8; ++i) {
    const bool on = i < count;
    valid[i] = on ? -1 : 0;
    const Ray& r = rays[on ? i : 0];
    rh.ray.org_x[i] = r.org.x;
    rh.ray.org_y[i] = r.org.y;
    rh.ray.org_z[i] = r.org.z;
    rh.ray.dir_x[i] = r.dir.x;
    rh.ray.dir_y[i] = r.dir.y;
    rh.ray.dir_z[i] = r.dir.z;
    rh.ray.tnear[i] = r.tnear;
    rh.ray.tfar[i] = r.tfar;
    rh.ray.time[i] = 0;
    rh.ray.mask[i] = 0xffffffffu;
    rh.ray.id[i] = i;
    rh.ray.flags[i] = 0;
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  rtcIntersect8(valid, impl_->scene, &ctx, &rh);
  for (int i = 0; i < count; ++i) {
    Hit& hit = hits[i];
    if (rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      hit = Hit{};
      continue;
    }
    const GeomInfo& info = *impl_->geoms[rh.hit.geomID[i]];
    hit.t = rh.ray.tfar[i];
    hit.object = info.ObjectOf(rh.hit.primID[i]);
    hit.primitive = info.kind == GeomKind::kMesh ? rh.hit.primID[i] : 0;
    hit.material = info.MaterialOf(rh.hit.primID[i]);
    hit.u = rh.hit.u[i];
    hit.v = rh.hit.v[i];
    hit.geometric_normal = Vec3f(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]);
    if (info.kind == GeomKind::kSpheres) RefineSphereHit(scene_.spheres[hit.object], rays[i], &hit);
  }
}

RGB Accel::Transmittance(const Ray& ray) const {
  RGB out;
  TransmittancePacket(&ray, 1, &out);
  return out;
}

void Accel::TransmittancePacket(const Ray* rays, int count, RGB* out) const {
  ShadowContext ctx;
  rtcInitIntersectContext(&ctx.base);
  ctx.Reset();
  alignas(32) int valid[8];
  alignas(32) RTCRay8 r;
  for (int i = 0; i < 8; ++i) {
    const bool on = i < count;
    valid[i] = on ? -1 : 0;
    const Ray& ray = rays[on ? i : 0];
    r.org_x[i] = ray.org.x;
    r.org_y[i] = ray.org.y;
    r.org_z[i] = ray.org.z;
    r.dir_x[i] = ray.dir.x;
    r.dir_y[i] = ray.dir.y;
    r.dir_z[i] = ray.dir.z;
    r.tnear[i] = ray.tnear;
    r.tfar[i] = ray.tfar;
    r.time[i] = 0;
    r.mask[i] = 0xffffffffu;
    r.id[i] = static_cast<unsigned>(i);
    r.flags[i] = 0;
  }
  rtcOccluded8(valid, impl_->scene, &ctx.base, &r);
  for (int i = 0; i < count; ++i) {
    if (r.tfar[i] == -INFINITY) {
      out[i] = RGB(0);
    } else {
      const double* t = ctx.transmittance[i];
      out[i] = RGB(static_cast<float>(t[0]), static_cast<float>(t[1]), static_cast<float>(t[2]));
    }
  }
}

std::string Accel::EmbreeVersion() { return RTC_VERSION_STRING; }

std::string Accel::EmbreeIsa() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl")) return "AVX512";
  if (__builtin_cpu_supports("avx2")) return "AVX2";
  if (__builtin_cpu_supports("avx")) return "AVX";
  if (__builtin_cpu_supports("sse4.2")) return "SSE4.2";
  return "SSE2";
}

}  // namespace rowtrace
