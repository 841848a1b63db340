#include "accel/flat_intersector.h"

#include <algorithm>
#include <cmath>

#include "accel/shapes.h"

namespace rowtrace {

namespace {

constexpr int kLanes = kPacketSize;
static_assert(kLanes == 8, "the lane vectors below hold eight floats");

// Eight lanes as one value (GCC's vector extension): the compiler emits one AVX instruction
// per operation, or two SSE ones on older CPUs. Comparisons give -1 (true) or 0 per lane.
// They go in and out of functions by reference: passed by value without AVX (a
// ROWTRACE_NATIVE=OFF build) they would take an ABI GCC warns about.
typedef float Floats __attribute__((vector_size(32)));
typedef int32_t Mask __attribute__((vector_size(32)));

bool Any(const Mask& m) {
  int32_t any = 0;
  for (int i = 0; i < kLanes; ++i) any |= m[i];
  return any != 0;
}

void SqrtInPlace(Floats* x) {
  for (int i = 0; i < kLanes; ++i) (*x)[i] = std::sqrt((*x)[i]);
}

// A packet's rays, field by field; lanes past `count` repeat ray 0, so every lane computes
// on sane numbers and nothing needs a mask until the results are read.
struct Lanes {
  Floats ox, oy, oz, dx, dy, dz, tnear, tfar;
  Floats inv_dd;  // 1 / |dir|^2

  Lanes(const Ray* rays, int count) {
    for (int i = 0; i < kLanes; ++i) {
      const Ray& r = rays[i < count ? i : 0];
      ox[i] = r.org.x, oy[i] = r.org.y, oz[i] = r.org.z;
      dx[i] = r.dir.x, dy[i] = r.dir.y, dz[i] = r.dir.z;
      tnear[i] = r.tnear, tfar[i] = r.tfar;
    }
    inv_dd = 1.0f / (dx * dx + dy * dy + dz * dz);
  }
  Vec3f Org(int i) const { return Vec3f(ox[i], oy[i], oz[i]); }
  Vec3f Dir(int i) const { return Vec3f(dx[i], dy[i], dz[i]); }
};

// The two roots of each lane's ray with a sphere, from the distance between the centre and
// the ray's line (no cancellation between |org - centre|^2 and r^2). `hits` is false where
// the line misses.
struct SphereRoots {
  Floats t1, t2;
  Mask hits;
};

inline SphereRoots SolveSphere(const Lanes& l, float cx, float cy, float cz, float radius_sq) {
  const Floats ocx = l.ox - cx, ocy = l.oy - cy, ocz = l.oz - cz;
  const Floats t_mid = -(ocx * l.dx + ocy * l.dy + ocz * l.dz) * l.inv_dd;
  const Floats px = ocx + t_mid * l.dx, py = ocy + t_mid * l.dy, pz = ocz + t_mid * l.dz;
  const Floats h = radius_sq - (px * px + py * py + pz * pz);
  const Mask hits = h >= 0;
  Floats half = (hits ? h : Floats{}) * l.inv_dd;
  SqrtInPlace(&half);
  return SphereRoots{t_mid - half, t_mid + half, hits};
}

// The edge test of a ray against one triangle, relative to the ray's origin: the signed
// volumes of the ray with each edge are the unnormalised barycentrics, and the ray crosses
// the triangle where all three share a sign. Each edge's volume is computed with its two
// end points in one fixed order, whichever triangle it belongs to, so two triangles that
// share an edge see exactly opposite values on it: no ray slips between them.
struct TriangleCrossing {
  Floats t, u, v;
  Mask ok;  // crosses inside (tnear, tfar)
};

inline TriangleCrossing CrossTriangle(const Lanes& l, const FlatTriangle& tri) {
  Floats w[3];
  for (int e = 0; e < 3; ++e) {
    const Vec3f& p = tri.edge_from[e];
    const Vec3f& q = tri.edge_to[e];
    const Floats px = p.x - l.ox, py = p.y - l.oy, pz = p.z - l.oz;
    const Floats qx = q.x - l.ox, qy = q.y - l.oy, qz = q.z - l.oz;
    w[e] = tri.edge_sign[e] *
           (l.dx * (py * qz - pz * qy) + l.dy * (pz * qx - px * qz) + l.dz * (px * qy - py * qx));
  }
  const Floats w0 = w[0], w1 = w[1], w2 = w[2];
  const Mask same_side = ((w0 >= 0) & (w1 >= 0) & (w2 >= 0)) | ((w0 <= 0) & (w1 <= 0) & (w2 <= 0));
  const Floats det = w0 + w1 + w2;
  const Floats inv = 1.0f / det;
  const Floats t =
      ((tri.v0.x - l.ox) * tri.ng.x + (tri.v0.y - l.oy) * tri.ng.y + (tri.v0.z - l.oz) * tri.ng.z) *
      inv;
  const Mask ok = same_side & (det != 0) & (t > l.tnear) & (t < l.tfar);
  return TriangleCrossing{t, w1 * inv, w2 * inv, ok};
}

// Light left on a shadow ray: the product of the transmission colours crossed so far, in
// double so that it does not depend on the order the surfaces are met in.
struct Shadow {
  double t[kLanes][3];
  Mask blocked;

  explicit Shadow(int count) {
    for (int i = 0; i < kLanes; ++i) {
      t[i][0] = t[i][1] = t[i][2] = 1.0;
      blocked[i] = i >= count ? -1 : 0;
    }
  }
  bool AllBlocked() const {
    int32_t all = -1;
    for (int i = 0; i < kLanes; ++i) all &= blocked[i];
    return all != 0;
  }
  // Lanes in `crossed` meet the surface `times` times (1 or 2 per lane).
  void Cross(const Mask& crossed, const Floats* times, const Material& m) {
    if (!m.Transmissive()) {
      blocked |= crossed;
      return;
    }
    for (int i = 0; i < kLanes; ++i) {
      if (!crossed[i] || blocked[i]) continue;
      double* tl = t[i];
      const int n = times ? static_cast<int>((*times)[i]) : 1;
      for (int c = 0; c < n; ++c) {
        tl[0] *= m.transmission.r;
        tl[1] *= m.transmission.g;
        tl[2] *= m.transmission.b;
      }
      if (std::max(tl[0], std::max(tl[1], tl[2])) < kOpaqueEnough) blocked[i] = -1;
    }
  }
};

}  // namespace

template <typename MaskT>
void FlatIntersector::DropCutAway(const FlatTriangle& tri, const Ray* rays, int count,
                                  MaskT* ok) const {
  if (!tri.cutout) return;
  const TriangleMesh& mesh = scene_.meshes[tri.mesh];
  for (int i = 0; i < kLanes; ++i) {
    const Ray& r = rays[i < count ? i : 0];
    if ((*ok)[i] && CutAway(scene_, mesh, tri.primitive, r.org, r.dir)) (*ok)[i] = 0;
  }
}

bool FlatIntersector::Suits(const Scene& scene) {
  return scene.spheres.size() + 2 * scene.TriangleCount() + 8 * scene.cones.size() <= kMaxCost;
}

FlatIntersector::FlatIntersector(const Scene& scene) : scene_(scene) {
  for (const Sphere& s : scene.spheres) {
    cx_.push_back(s.center.x);
    cy_.push_back(s.center.y);
    cz_.push_back(s.center.z);
    radius_sq_.push_back(s.radius * s.radius);
    sphere_inside_only_.push_back(s.inside_only ? 1 : 0);
  }
  cone_base_ = scene.FirstConeObject();
  triangle_base_ = scene.FirstMeshObject();
  const uint32_t mesh_base = triangle_base_;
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
      triangles_.push_back(tri);
    }
  }
}

void FlatIntersector::IntersectPacket(const Ray* rays, int count, Hit* hits) const {
  Lanes l(rays, count);
  // What each lane hit: a sphere's index, cone_base_ + a cone's, triangle_base_ + a
  // triangle's, or -1.
  Mask code = Mask{} - 1;
  Floats hit_u{}, hit_v{};
  Vec3f cone_normal[kLanes];

  for (size_t s = 0; s < cx_.size(); ++s) {
    const SphereRoots r = SolveSphere(l, cx_[s], cy_[s], cz_[s], radius_sq_[s]);
    // An inside-only sphere is seen only from within: its far root.
    const Mask near_counts = sphere_inside_only_[s] ? Mask{} : Mask{} - 1;
    const Floats t = (near_counts & (r.t1 > l.tnear)) ? r.t1 : r.t2;
    const Mask ok = r.hits & (t > l.tnear) & (t < l.tfar);
    l.tfar = ok ? t : l.tfar;
    code = ok ? static_cast<int32_t>(s) : code;
  }
  for (size_t c = 0; c < scene_.cones.size(); ++c) {
    for (int i = 0; i < count; ++i) {
      float t;
      Vec3f n;
      if (!IntersectCone(scene_.cones[c], l.Org(i), l.Dir(i), l.tnear[i], l.tfar[i], &t, &n))
        continue;
      l.tfar[i] = t;
      code[i] = static_cast<int32_t>(cone_base_ + c);
      cone_normal[i] = n;
    }
  }
  for (size_t k = 0; k < triangles_.size(); ++k) {
    TriangleCrossing x = CrossTriangle(l, triangles_[k]);
    DropCutAway(triangles_[k], rays, count, &x.ok);
    l.tfar = x.ok ? x.t : l.tfar;
    hit_u = x.ok ? x.u : hit_u;
    hit_v = x.ok ? x.v : hit_v;
    code = x.ok ? static_cast<int32_t>(triangle_base_ + k) : code;
  }

  for (int i = 0; i < count; ++i) {
    Hit& hit = hits[i];
    hit = Hit{};
    if (code[i] < 0) continue;
    const auto c = static_cast<uint32_t>(code[i]);
    hit.t = l.tfar[i];
    if (c < cone_base_) {
      const Sphere& s = scene_.spheres[c];
      hit.object = c;
      hit.material = s.material;
      hit.geometric_normal = l.Org(i) + l.Dir(i) * hit.t - s.center;
      RefineSphereHit(s, rays[i], &hit);
    } else if (c < triangle_base_) {
      hit.object = c;
      hit.material = scene_.cones[c - cone_base_].material;
      hit.geometric_normal = cone_normal[i];
    } else {
      const FlatTriangle& tri = triangles_[c - triangle_base_];
      hit.object = tri.object;
      hit.primitive = tri.primitive;
      hit.material = tri.material;
      hit.u = hit_u[i];
      hit.v = hit_v[i];
      hit.geometric_normal = tri.ng;
    }
  }
}

void FlatIntersector::TransmittancePacket(const Ray* rays, int count, RGB* out) const {
  const Lanes l(rays, count);
  Shadow shadow(count);
  for (size_t s = 0; s < cx_.size() && !shadow.AllBlocked(); ++s) {
    const SphereRoots r = SolveSphere(l, cx_[s], cy_[s], cz_[s], radius_sq_[s]);
    const Mask near_counts = sphere_inside_only_[s] ? Mask{} : Mask{} - 1;
    const Mask near_in = near_counts & (r.t1 > l.tnear) & (r.t1 < l.tfar);
    const Mask far_in = (r.t2 > l.tnear) & (r.t2 < l.tfar);
    const Mask crossed = r.hits & (near_in | far_in);
    if (!Any(crossed)) continue;
    const Floats times = (near_in ? Floats{} + 1 : Floats{}) + (far_in ? Floats{} + 1 : Floats{});
    shadow.Cross(crossed, &times, scene_.materials[scene_.spheres[s].material]);
  }
  for (size_t c = 0; c < scene_.cones.size() && !shadow.AllBlocked(); ++c) {
    const Cone& cone = scene_.cones[c];
    const Material& m = scene_.materials[cone.material];
    for (int i = 0; i < count; ++i) {
      // A cone can be crossed twice; each crossing of a transparent one filters the light.
      float tnear = l.tnear[i];
      for (int crossing = 0; crossing < 2 && !shadow.blocked[i]; ++crossing) {
        float t;
        Vec3f n;
        if (!IntersectCone(cone, l.Org(i), l.Dir(i), tnear, l.tfar[i], &t, &n)) break;
        Mask lane{};
        lane[i] = -1;
        shadow.Cross(lane, nullptr, m);
        tnear = std::nextafter(t, INFINITY);
      }
    }
  }
  for (size_t k = 0; k < triangles_.size() && !shadow.AllBlocked(); ++k) {
    TriangleCrossing x = CrossTriangle(l, triangles_[k]);
    DropCutAway(triangles_[k], rays, count, &x.ok);
    if (!Any(x.ok)) continue;
    shadow.Cross(x.ok, nullptr, scene_.materials[triangles_[k].material]);
  }
  for (int i = 0; i < count; ++i) {
    const double* t = shadow.t[i];
    out[i] = shadow.blocked[i] ? RGB(0)
                               : RGB(static_cast<float>(t[0]), static_cast<float>(t[1]),
                                     static_cast<float>(t[2]));
  }
}

}  // namespace rowtrace
