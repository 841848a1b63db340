// The flat intersector's packet queries, included once per ISA by flat_kernels_*.cpp,
// each compiled for its ISA and with -ffp-contract=off. ROWTRACE_FLAT_KERNELS names the
// table it defines. Everything here is in an unnamed namespace: a function of this file
// left out of line must not be shared, by name, with code built for another ISA.
#pragma once

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "accel/flat_intersector.h"
#include "accel/ray_lanes_body.h"
#include "accel/shapes.h"

#ifndef ROWTRACE_FLAT_KERNELS
#error "define ROWTRACE_FLAT_KERNELS before including flat_kernels_body.h"
#endif

namespace rowtrace {

namespace {

constexpr int kLanes = kPacketSize;
static_assert(kLanes == 8, "the lane vectors below hold eight floats");

// Floats (ray_lanes_body.h) and Mask hold eight lanes: the compiler emits one AVX instruction
// per operation, or two SSE ones on older CPUs. Comparisons give -1 (true) or 0 per lane.
// They go in and out of functions by reference: passed by value without AVX (a
// ROWTRACE_NATIVE=OFF build) they would take an ABI GCC warns about.
typedef int32_t Mask __attribute__((vector_size(32)));

// Lane comparisons, -1 where true. Without AVX, GCC compares eight-lane vectors one lane
// at a time (scalar compares and branches: most of the SSE4.2 kernels' time); two four-lane
// halves keep them on whole registers, to the same bits.
#ifdef __AVX__
#define ROWTRACE_LANE_COMPARE(name, op) \
  inline Mask name(const Floats& a, const Floats& b) { return a op b; }
#else
// These return eight lanes by value, which GCC warns has another ABI without AVX; they are
// inlined, in this file's unnamed namespace, so no call between files takes that ABI.
#pragma GCC diagnostic ignored "-Wpsabi"
typedef float HalfFloats __attribute__((vector_size(16)));
typedef int32_t HalfMask __attribute__((vector_size(16)));
#define ROWTRACE_LANE_COMPARE(name, op)                    \
  inline Mask name(const Floats& a, const Floats& b) {     \
    HalfFloats a0, a1, b0, b1;                             \
    std::memcpy(&a0, &a, 16), std::memcpy(&a1, &a[4], 16); \
    std::memcpy(&b0, &b, 16), std::memcpy(&b1, &b[4], 16); \
    const HalfMask m0 = a0 op b0, m1 = a1 op b1;           \
    Mask m;                                                \
    std::memcpy(&m, &m0, 16), std::memcpy(&m[4], &m1, 16); \
    return m;                                              \
  }
#endif
ROWTRACE_LANE_COMPARE(Less, <)
ROWTRACE_LANE_COMPARE(Greater, >)
ROWTRACE_LANE_COMPARE(LessEqual, <=)
ROWTRACE_LANE_COMPARE(GreaterEqual, >=)
ROWTRACE_LANE_COMPARE(NotEqual, !=)
#undef ROWTRACE_LANE_COMPARE

// Whether any lane of `m` is set, and whether all are: one test of the whole vector (GCC
// reduces a lane loop one lane at a time).
#ifdef __AVX__
inline bool Any(const Mask& m) {
  const auto v = reinterpret_cast<__m256i>(m);
  return !_mm256_testz_si256(v, v);
}
inline bool All(const Mask& m) {
  return _mm256_movemask_ps(_mm256_castsi256_ps(reinterpret_cast<__m256i>(m))) == 0xff;
}
#else
inline bool Any(const Mask& m) {
  __m128i lo, hi;
  std::memcpy(&lo, &m, 16), std::memcpy(&hi, &m[4], 16);
  const __m128i v = _mm_or_si128(lo, hi);
  return !_mm_testz_si128(v, v);
}
inline bool All(const Mask& m) {
  __m128i lo, hi;
  std::memcpy(&lo, &m, 16), std::memcpy(&hi, &m[4], 16);
  return (_mm_movemask_ps(_mm_castsi128_ps(lo)) & _mm_movemask_ps(_mm_castsi128_ps(hi))) == 0xf;
}
#endif

void SqrtInPlace(Floats* x) {
  for (int i = 0; i < kLanes; ++i) (*x)[i] = std::sqrt((*x)[i]);
}

// A packet's rays, field by field; lanes past `count` repeat ray 0, so every lane computes
// on sane numbers and nothing needs a mask until the results are read.
struct Lanes {
  Floats ox, oy, oz, dx, dy, dz, tnear, tfar;
  Floats inv_dd;  // 1 / |dir|^2

  Lanes(const Ray* rays, int count) {
    Floats* const field[kLanes] = {&ox, &oy, &oz, &dx, &dy, &dz, &tnear, &tfar};
    RayFields(rays, count, field);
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

// False, and `roots` left as it was, where no lane's line meets the sphere.
inline bool SolveSphere(const Lanes& l, float cx, float cy, float cz, float radius_sq,
                        SphereRoots* roots) {
  const Floats ocx = l.ox - cx, ocy = l.oy - cy, ocz = l.oz - cz;
  const Floats t_mid = -(ocx * l.dx + ocy * l.dy + ocz * l.dz) * l.inv_dd;
  const Floats px = ocx + t_mid * l.dx, py = ocy + t_mid * l.dy, pz = ocz + t_mid * l.dz;
  const Floats h = radius_sq - (px * px + py * py + pz * pz);
  const Mask hits = GreaterEqual(h, Floats{});
  if (!Any(hits)) return false;
  Floats half = (hits ? h : Floats{}) * l.inv_dd;
  SqrtInPlace(&half);
  *roots = SphereRoots{t_mid - half, t_mid + half, hits};
  return true;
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
  const Floats zero{};
  const Mask same_side =
      (GreaterEqual(w0, zero) & GreaterEqual(w1, zero) & GreaterEqual(w2, zero)) |
      (LessEqual(w0, zero) & LessEqual(w1, zero) & LessEqual(w2, zero));
  if (!Any(same_side)) return TriangleCrossing{zero, zero, zero, Mask{}};
  const Floats det = w0 + w1 + w2;
  const Floats inv = 1.0f / det;
  const Floats t =
      ((tri.v0.x - l.ox) * tri.ng.x + (tri.v0.y - l.oy) * tri.ng.y + (tri.v0.z - l.oz) * tri.ng.z) *
      inv;
  const Mask ok = same_side & NotEqual(det, zero) & Greater(t, l.tnear) & Less(t, l.tfar);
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
  bool AllBlocked() const { return All(blocked); }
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

// The triangle each lane's ray leaves, as lane vectors; no lane names one without `left`.
struct LeftLanes {
  Mask object, primitive;
  bool any = false;  // whether some lane leaves a triangle

  LeftLanes(const LeftTriangle* left, int count) {
    if (!left) return;
    for (int i = 0; i < kLanes; ++i) {
      const LeftTriangle l = i < count ? left[i] : LeftTriangle{};
      object[i] = static_cast<int32_t>(l.object);
      primitive[i] = static_cast<int32_t>(l.primitive);
      any |= l.object != kNoObject;
    }
  }
  // Clears the lanes of `ok` whose ray leaves `tri`: they do not meet it.
  void Pass(const FlatTriangle& tri, Mask* ok) const {
    if (any)
      *ok &= ~((object == static_cast<int32_t>(tri.object)) &
               (primitive == static_cast<int32_t>(tri.primitive)));
  }
};

// Clears the lanes of `ok` whose ray meets the triangle where its texture cuts it away
// (scene.h's CutAway, built for the baseline ISA: the same bits whichever kernel calls it).
inline void DropCutAway(const FlatScene& f, const FlatTriangle& tri, const Ray* rays, int count,
                        Mask* ok) {
  if (!tri.cutout) return;
  const TriangleMesh& mesh = f.scene->meshes[tri.mesh];
  for (int i = 0; i < kLanes; ++i) {
    const Ray& r = rays[i < count ? i : 0];
    if ((*ok)[i] && CutAway(*f.scene, mesh, tri.primitive, r.org, r.dir)) (*ok)[i] = 0;
  }
}

void IntersectPacket(const FlatScene& f, const Ray* rays, int count, Hit* hits,
                     const LeftTriangle* left) {
  Lanes l(rays, count);
  const LeftLanes leaving(left, count);
  // What each lane hit: a sphere's index, f.cone_base + a cone's, f.triangle_base + a
  // triangle's, or -1.
  Mask code = Mask{} - 1;
  Floats hit_u{}, hit_v{};
  Vec3f cone_normal[kLanes];

  for (size_t s = 0; s < f.cx.size(); ++s) {
    SphereRoots r;
    if (!SolveSphere(l, f.cx[s], f.cy[s], f.cz[s], f.radius_sq[s], &r)) continue;
    // An inside-only sphere is seen only from within: its far root.
    const Mask near_counts = f.sphere_inside_only[s] ? Mask{} : Mask{} - 1;
    const Floats t = (near_counts & Greater(r.t1, l.tnear)) ? r.t1 : r.t2;
    const Mask ok = r.hits & Greater(t, l.tnear) & Less(t, l.tfar);
    l.tfar = ok ? t : l.tfar;
    code = ok ? static_cast<int32_t>(s) : code;
  }
  for (size_t c = 0; c < f.scene->cones.size(); ++c) {
    for (int i = 0; i < count; ++i) {
      float t;
      Vec3f n;
      if (!IntersectCone(f.scene->cones[c], l.Org(i), l.Dir(i), l.tnear[i], l.tfar[i], &t, &n))
        continue;
      l.tfar[i] = t;
      code[i] = static_cast<int32_t>(f.cone_base + c);
      cone_normal[i] = n;
    }
  }
  for (size_t k = 0; k < f.triangles.size(); ++k) {
    TriangleCrossing x = CrossTriangle(l, f.triangles[k]);
    leaving.Pass(f.triangles[k], &x.ok);
    DropCutAway(f, f.triangles[k], rays, count, &x.ok);
    l.tfar = x.ok ? x.t : l.tfar;
    hit_u = x.ok ? x.u : hit_u;
    hit_v = x.ok ? x.v : hit_v;
    code = x.ok ? static_cast<int32_t>(f.triangle_base + k) : code;
  }

  for (int i = 0; i < count; ++i) {
    Hit& hit = hits[i];
    hit = Hit{};
    if (code[i] < 0) continue;
    const auto c = static_cast<uint32_t>(code[i]);
    hit.t = l.tfar[i];
    if (c < f.cone_base) {
      const Sphere& s = f.scene->spheres[c];
      hit.object = c;
      hit.material = s.material;
      hit.geometric_normal = l.Org(i) + l.Dir(i) * hit.t - s.center;
      RefineSphereHit(s, rays[i], &hit);
    } else if (c < f.triangle_base) {
      hit.object = c;
      hit.material = f.scene->cones[c - f.cone_base].material;
      hit.geometric_normal = cone_normal[i];
    } else {
      const FlatTriangle& tri = f.triangles[c - f.triangle_base];
      hit.object = tri.object;
      hit.primitive = tri.primitive;
      hit.material = tri.material;
      hit.u = hit_u[i];
      hit.v = hit_v[i];
      hit.geometric_normal = tri.ng;
    }
  }
}

void TransmittancePacket(const FlatScene& f, const Ray* rays, int count, RGB* out,
                         const LeftTriangle* left) {
  const Lanes l(rays, count);
  const LeftLanes leaving(left, count);
  Shadow shadow(count);
  for (size_t s = 0; s < f.cx.size() && !shadow.AllBlocked(); ++s) {
    SphereRoots r;
    if (!SolveSphere(l, f.cx[s], f.cy[s], f.cz[s], f.radius_sq[s], &r)) continue;
    const Mask near_counts = f.sphere_inside_only[s] ? Mask{} : Mask{} - 1;
    const Mask near_in = near_counts & Greater(r.t1, l.tnear) & Less(r.t1, l.tfar);
    const Mask far_in = Greater(r.t2, l.tnear) & Less(r.t2, l.tfar);
    const Mask crossed = r.hits & (near_in | far_in);
    if (!Any(crossed)) continue;
    const Floats times = (near_in ? Floats{} + 1 : Floats{}) + (far_in ? Floats{} + 1 : Floats{});
    shadow.Cross(crossed, &times, f.scene->materials[f.scene->spheres[s].material]);
  }
  for (size_t c = 0; c < f.scene->cones.size() && !shadow.AllBlocked(); ++c) {
    const Cone& cone = f.scene->cones[c];
    const Material& m = f.scene->materials[cone.material];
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
  for (size_t k = 0; k < f.triangles.size() && !shadow.AllBlocked(); ++k) {
    TriangleCrossing x = CrossTriangle(l, f.triangles[k]);
    leaving.Pass(f.triangles[k], &x.ok);
    DropCutAway(f, f.triangles[k], rays, count, &x.ok);
    if (!Any(x.ok)) continue;
    shadow.Cross(x.ok, nullptr, f.scene->materials[f.triangles[k].material]);
  }
  for (int i = 0; i < count; ++i) {
    const double* t = shadow.t[i];
    out[i] = shadow.blocked[i] ? RGB(0)
                               : RGB(static_cast<float>(t[0]), static_cast<float>(t[1]),
                                     static_cast<float>(t[2]));
  }
}

}  // namespace

const FlatKernels ROWTRACE_FLAT_KERNELS = {IntersectPacket, TransmittancePacket};

}  // namespace rowtrace
