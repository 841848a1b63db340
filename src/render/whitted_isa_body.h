// Whitted shading, included once per ISA by whitted_isa_*.cpp: each compiles it for its
// ISA, without contraction into fused multiply-adds, so that every ISA gives the same bits.
// Only whitted_isa_*.cpp may include it: anywhere else it would instantiate these templates
// in code built for another ISA.
#pragma once

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/hash_rng.h"
#include "render/render_internal.h"
#ifdef ROWTRACE_RAY_LOG
#include "render/ray_log.h"
#endif
#include "render/specular_power.h"
#include "render/whitted.h"
#include "scene/checker.h"
#include "scene/specular.h"

#ifndef ROWTRACE_RENDER_ISA
#error "define ROWTRACE_RENDER_ISA before including whitted_isa_body.h"
#endif

namespace rowtrace {
namespace {

uint64_t MixSignature(uint64_t signature, uint32_t object, uint32_t branch) {
  return Mix64(signature ^ ((static_cast<uint64_t>(branch) << 32) | object));
}

}  // namespace

// A hit prepared for shading: the point, both normals facing the incoming ray.
struct WhittedIntegrator::Surface {
  Vec3f p, n, ng, dir;
  bool entering;
  float epsilon;
  RGB pigment;
  LeftTriangle left;  // the triangle hit, which the rays leaving it pass; none for a curved hit
};

template <Isa I>
void WhittedIntegrator::IntersectBatch(const Ray* rays, int count, Hit* hits,
                                       const LeftTriangle* left) const {
  for (int i0 = 0; i0 < count; i0 += kPacketSize) {
    const int n = std::min(kPacketSize, count - i0);
    accel_.IntersectPacket(rays + i0, n, hits + i0, left ? left + i0 : nullptr);
#ifdef ROWTRACE_RAY_LOG
    if (log_) log_->Add(RayLog::kClosest, rays + i0, n);
#endif
  }
}

template <Isa I>
void WhittedIntegrator::ShadeBatch(const Ray* rays, const SampleKey* keys, const Hit* hits,
                                   int count, int depth, const float* weights, uint64_t* signatures,
                                   RGB* colors, RayStats* stats) const {
  DCHECK_LE(count, kShadeBatch);
  BatchArray<Surface, kShadeBatch> surf;
  SetUpSurfaces<I>(rays, hits, count, depth, signatures, surf, colors);
  AddDirectLight<I>(hits, keys, count, depth, surf, colors, stats);
  if (occlusion_.samples > 0) AddOcclusion<I>(hits, keys, count, depth, surf, colors, stats);
  if (depth >= max_depth_) return;
  FollowSpecular<I>(hits, keys, count, depth, weights, surf, signatures, colors, stats);
}

template <Isa I>
void WhittedIntegrator::SetUpSurfaces(const Ray* rays, const Hit* hits, int count, int depth,
                                      uint64_t* signatures, Surface* surf, RGB* colors) const {
  const uint32_t nspheres = scene_.FirstConeObject();
  const uint32_t mesh_base = scene_.FirstMeshObject();
  for (int k = 0; k < count; ++k) {
    const Hit& hit = hits[k];
    signatures[k] = MixSignature(0, hit.object, static_cast<uint32_t>(depth));
    if (!hit.valid()) {
      colors[k] = scene_.background;
      continue;
    }
    const Material& m = scene_.materials[hit.material];
    Surface& s = surf[k];
    const float dir_length = Length(rays[k].dir);
    s.dir = rays[k].dir / dir_length;
    s.p = rays[k].org + rays[k].dir * hit.t;
    // Geometric normal, and the shading normal (smooth for spheres and normal-carrying meshes).
    const TriangleMesh* mesh = hit.object >= mesh_base && hit.object < scene_.FirstDiscObject()
                                   ? &scene_.meshes[hit.object - mesh_base]
                                   : nullptr;
    s.left = LeftTriangle{};
    if (hit.object < nspheres) {
      const Sphere& sp = scene_.spheres[hit.object];
      s.n = Normalize(s.p - sp.center);
      s.ng = s.n;
      s.p = sp.center + s.n * sp.radius;  // back onto the surface: far rays carry float error in t
    } else {
      s.ng = Normalize(hit.geometric_normal);
      s.n = s.ng;
    }
    // The hit point's own error, which a ray leaving it must clear: a sphere's or cone's
    // rounding scales with its coordinates' magnitude, and a far ray's with the distance it
    // travelled. A triangle's point goes back onto its plane, and its rays pass it (they
    // cannot meet a plane twice), so only the point's own rounding is left, however far the
    // triangle reaches.
    if (mesh) {
      s.p = OntoPlane(s.p, mesh->positions[mesh->indices[3 * static_cast<size_t>(hit.primitive)]],
                      hit.geometric_normal);
      s.left = LeftTriangle{hit.object, hit.primitive};
      s.epsilon =
          kOffsetPerMagnitude * std::max({std::abs(s.p.x), std::abs(s.p.y), std::abs(s.p.z)});
    } else {
      s.epsilon = kOffsetPerMagnitude * CurvedMagnitude(hit) + 1e-6f * hit.t * dir_length;
    }
    if (mesh && !mesh->normals.empty()) {
      const uint32_t* tri = &mesh->indices[3 * static_cast<size_t>(hit.primitive)];
      const float w = 1.0f - hit.u - hit.v;
      s.n = Normalize(mesh->normals[tri[0]] * w + mesh->normals[tri[1]] * hit.u +
                      mesh->normals[tri[2]] * hit.v);
      // Vertex normals that cancel (opposite ones across a face) leave no direction.
      if (!IsFinite(s.n)) s.n = s.ng;
    }
    // Face both normals towards the incoming ray; remember which side we came from.
    s.entering = Dot(s.dir, s.ng) < 0;
    if (!s.entering) s.ng = -s.ng;
    if (Dot(s.n, s.ng) < 0) s.n = -s.n;
    // Adaptive sampling also tells checker cells apart along the path, such as those seen
    // through glass; interpolation's signatures stay as they were.
    if (cells_in_signatures_ && m.pigment.checker_other) {
      uint64_t cell;
      s.pigment =
          CheckerCellAt(m.pigment, s.p, &cell) == 0 ? m.pigment.color : *m.pigment.checker_other;
      signatures[k] = Mix64(signatures[k] ^ cell);
    } else {
      s.pigment =
          CheckerCellAt(m.pigment, s.p, nullptr) == 0 ? m.pigment.color : *m.pigment.checker_other;
    }
    if (m.pigment.image >= 0) {
      const TexCoord t = m.pigment.ImageCoordAt(s.p);
      s.pigment = scene_.textures[static_cast<size_t>(m.pigment.image)].ColorAt(t.u, t.v);
    }
    if (mesh && (!mesh->colors.empty() || !mesh->texcoords.empty()))
      s.pigment = MeshPigment(*mesh, m, rays[k], hit, s.pigment);
    colors[k] = m.ambient * scene_.ambient * s.pigment;
  }
}

namespace {

// Two unit vectors that make a right-handed frame with unit `n` (Duff et al., "Building an
// Orthonormal Basis, Revisited", 2017).
void FrameAbout(const Vec3f& n, Vec3f* a, Vec3f* b) {
  const float sign = std::copysign(1.0f, n.z);
  const float p = -1.0f / (sign + n.z);
  const float q = n.x * n.y * p;
  *a = Vec3f(1.0f + sign * n.x * n.x * p, sign * q, -sign * n.x);
  *b = Vec3f(q, sign + n.y * n.y * p, -n.y);
}

// The point (u, v) of the unit square maps to on the unit disc, area for area.
void OnUnitDisc(UnitPoint2 p, float* x, float* y) {
  const float r = std::sqrt(p.u), phi = 6.28318531f * p.v;
  *x = r * std::cos(phi);
  *y = r * std::sin(phi);
}

// The point of area light `light` that sample point `sp` names, as seen from `from`; false
// where `from` lies inside a sphere light, which shines on nothing there.
bool PointOnLight(const Light& light, const Vec3f& from, UnitPoint2 sp, Vec3f* point) {
  if (light.kind == LightKind::kQuad) {
    *point = light.position + light.edge1 * (sp.u - 0.5f) + light.edge2 * (sp.v - 0.5f);
    return true;
  }
  const Vec3f toward = light.position - from;
  const float d = Length(toward);
  if (!(d > light.radius)) return false;
  Vec3f a, b;
  FrameAbout(toward * (1.0f / d), &a, &b);
  float x, y;
  OnUnitDisc(sp, &x, &y);
  *point = light.position + a * (light.radius * x) + b * (light.radius * y);
  return true;
}

}  // namespace

template <Isa I>
void WhittedIntegrator::TraceTransmittance(const Ray* rays, int count, const LeftTriangle* left,
                                           RGB* passed) const {
  for (int i0 = 0; i0 < count; i0 += kPacketSize) {
    const int m = std::min(kPacketSize, count - i0);
    accel_.TransmittancePacket(rays + i0, m, passed + i0, left + i0);
#ifdef ROWTRACE_RAY_LOG
    if (log_) log_->Add(RayLog::kShadow, rays + i0, m);
#endif
  }
}

template <Isa I>
void WhittedIntegrator::AddDirectLight(const Hit* hits, const SampleKey* keys, int count, int depth,
                                       const Surface* surf, RGB* colors, RayStats* stats) const {
  // The batch's shadow rays to each light (to each of an area light's sample points in
  // turn), packed into packets. A surface's light is worked out first: where it is black (a
  // glass face away from its highlight) no shadow ray could add anything, and none is cast.
  const float scale = occlusion_.direct_scale;
  for (uint32_t li = 0; li < scene_.lights.size(); ++li) {
    const Light& light = scene_.lights[li];
    const bool area = light.Area();
    const uint32_t samples = area ? static_cast<uint32_t>(light.samples) : 1;
    // A point light's colour times exactly the scale (1 without occlusion).
    const RGB light_color = light.color * (scale / static_cast<float>(samples));
    const uint32_t stream = SampleStream(depth, li);
    for (uint32_t j = 0; j < samples; ++j) {
      BatchArray<Ray, kShadeBatch> shadow;
      BatchArray<RGB, kShadeBatch> local_of;
      BatchArray<LeftTriangle, kShadeBatch> left;
      int lane[kShadeBatch];
      int n = 0;
      for (int k = 0; k < count; ++k) {
        if (!hits[k].valid()) continue;
        const Surface& s = surf[k];
        Vec3f point = light.position;
        if (area && !PointOnLight(light, s.p,
                                  SamplePoint(keys[k], SampleDimension::kLight, stream, samples, j),
                                  &point))
          continue;
        Vec3f to_light = point - s.p;
        const float dist = Length(to_light);
        to_light = to_light * (1.0f / dist);
        const float ndl = Dot(s.n, to_light);
        // No shadow ray where the surface faces away from the light (the SPD protocol).
        if (ndl <= 0 || Dot(s.ng, to_light) <= 0) continue;
        const Material& m = scene_.materials[hits[k].material];
        RGB local = (m.diffuse * ndl) * s.pigment;
        if (m.specular > 0) {
          const float r_dot_v = -Dot(Reflect(-to_light, s.n), s.dir);
          // At or below the floor the power is 0, and adding it would change nothing.
          if (r_dot_v > phong_floor_[hits[k].material])
            local += RGB(m.specular * SpecularPower(r_dot_v, m.shininess));
        }
        if (local.IsBlack()) continue;
        shadow[n] = Ray{s.p + s.ng * s.epsilon, to_light, 0.0f, dist - s.epsilon};
        local_of[n] = local;
        left[n] = s.left;
        lane[n++] = k;
      }
      if (n == 0) continue;
      (area ? stats->light_sample : stats->shadow) += static_cast<uint64_t>(n);
      BatchArray<RGB, kShadeBatch> passed;
      TraceTransmittance<I>(shadow, n, left, passed);
      for (int i = 0; i < n; ++i)
        if (!passed[i].IsBlack()) colors[lane[i]] += light_color * passed[i] * local_of[i];
    }
  }
}

template <Isa I>
void WhittedIntegrator::AddOcclusion(const Hit* hits, const SampleKey* keys, int count, int depth,
                                     const Surface* surf, RGB* colors, RayStats* stats) const {
  const AmbientOcclusion& ao = occlusion_;
  const uint32_t samples = static_cast<uint32_t>(ao.samples);
  const uint32_t stream = SampleStream(depth);
  // Each lane's rays, in order, in runs of up to kShadeBatch across lanes; a lane's light is
  // summed in its rays' order, whichever runs they fell in.
  BatchArray<RGB, kShadeBatch> open_sky;  // per lane: the sum of what its rays let through
  for (int k = 0; k < count; ++k) open_sky[k] = RGB(0);
  int k = 0;
  uint32_t j = 0;  // the next ray: lane k's ray j
  Vec3f a, b;      // lane k's frame
  for (;;) {
    BatchArray<Ray, kShadeBatch> rays;
    BatchArray<LeftTriangle, kShadeBatch> left;
    int lane[kShadeBatch];
    int n = 0;
    while (n < kShadeBatch && k < count) {
      if (j == samples || !hits[k].valid() || !(scene_.materials[hits[k].material].diffuse > 0)) {
        ++k;
        j = 0;
        continue;
      }
      const Surface& s = surf[k];
      if (j == 0) FrameAbout(s.n, &a, &b);
      // Cosine-distributed about the shading normal: the fraction of rays that find the sky
      // is the surface's share of it. Rays below the true surface count as blocked.
      float x, y;
      OnUnitDisc(SamplePoint(keys[k], SampleDimension::kOcclusion, stream, samples, j++), &x, &y);
      const Vec3f dir = a * x + b * y + s.n * std::sqrt(std::max(0.0f, 1.0f - x * x - y * y));
      if (!(Dot(dir, s.ng) > 0)) continue;
      rays[n] = Ray{s.p + s.ng * s.epsilon, dir, 0.0f, ao.distance};
      left[n] = s.left;
      lane[n++] = k;
    }
    if (n == 0) break;
    stats->occlusion += static_cast<uint64_t>(n);
    BatchArray<RGB, kShadeBatch> passed;
    TraceTransmittance<I>(rays, n, left, passed);
    for (int i = 0; i < n; ++i) open_sky[lane[i]] += passed[i];
  }
  const float inv = 1.0f / static_cast<float>(samples);
  for (int i = 0; i < count; ++i) {
    if (open_sky[i].IsBlack()) continue;
    const Material& m = scene_.materials[hits[i].material];
    colors[i] += ao.color * (m.diffuse * inv) * open_sky[i] * surf[i].pigment;
  }
}

template <Isa I>
void WhittedIntegrator::FollowSpecular(const Hit* hits, const SampleKey* keys, int count, int depth,
                                       const float* weights, const Surface* surf,
                                       uint64_t* signatures, RGB* colors, RayStats* stats) const {
  // The batch's reflected rays, then its refracted ones, go one level deeper as one list, so
  // that rays below a batch share packets whatever path led to them. Chains in glass and
  // between mirrors thin out level by level, and as separate lists of each kind they would
  // reach the intersector one ray at a time.
  // A ray whose weight (the largest channel of the product of the factors along its path)
  // falls below min_weight is not cast: it could change the pixel by less than that.
  constexpr int kMax = 2 * kShadeBatch;
  BatchArray<Ray, kMax> sub;
  BatchArray<RGB, kMax> factor;
  float sub_weight[kMax];
  int lane[kMax];
  int nrefl = 0, nrefr = 0;  // refracted rays wait at kShadeBatch onwards
  const float min_weight = min_weight_;
  for (int k = 0; k < count; ++k) {
    if (!hits[k].valid()) continue;
    const Surface& s = surf[k];
    const Material::SpecularWeights w =
        SpecularWeightsOf(scene_.materials[hits[k].material], s.dir, s.n, s.entering);
    const float weight = weights ? weights[k] : 1.0f;
    const float wr = weight * w.reflect.MaxComponent(), wt = weight * w.transmit.MaxComponent();
    if (!w.reflect.IsBlack() && wr >= min_weight) {
      Vec3f rdir = Reflect(s.dir, s.n);
      if (Dot(rdir, s.ng) <= 0) rdir = Reflect(s.dir, s.ng);  // smooth normals can point it inside
      sub[nrefl] = Ray{s.p + s.ng * s.epsilon, rdir, 0.0f, INFINITY};
      factor[nrefl] = w.reflect;
      sub_weight[nrefl] = wr;
      lane[nrefl++] = k;
    }
    if (!w.transmit.IsBlack() && wt >= min_weight) {
      const int i = kShadeBatch + nrefr++;
      sub[i] = Ray{s.p - s.ng * s.epsilon, w.refracted_dir, 0.0f, INFINITY};
      factor[i] = w.transmit;
      sub_weight[i] = wt;
      lane[i] = k;
    }
  }
  const int n = nrefl + nrefr;
  if (n == 0) return;
  if (nrefl < kShadeBatch) {  // else the refracted rays already follow the reflected ones
    std::copy_n(&sub[kShadeBatch], nrefr, &sub[nrefl]);
    std::copy_n(&factor[kShadeBatch], nrefr, &factor[nrefl]);
    std::copy_n(&sub_weight[kShadeBatch], nrefr, &sub_weight[nrefl]);
    std::copy_n(&lane[kShadeBatch], nrefr, &lane[nrefl]);
  }
  stats->secondary += static_cast<uint64_t>(n);
  BatchArray<LeftTriangle, kMax> sub_left;
  BatchArray<SampleKey, kMax> sub_keys;
  for (int i = 0; i < n; ++i) sub_left[i] = surf[lane[i]].left;
  if (keys)
    for (int i = 0; i < n; ++i) sub_keys[i] = keys[lane[i]];
  BatchArray<RGB, kMax> sub_color;
  uint64_t sub_sig[kMax];
  for (int i0 = 0; i0 < n; i0 += kShadeBatch) {
    // A copy, not the member: std::min's reference would make these per-ISA objects define
    // it (tests/isa.sh).
    const int m = std::min(int{kShadeBatch}, n - i0);
    BatchArray<Hit, kShadeBatch> sub_hits;
    IntersectBatch<I>(&sub[i0], m, sub_hits, &sub_left[i0]);
    ShadeBatch<I>(&sub[i0], keys ? &sub_keys[i0] : nullptr, sub_hits, m, depth + 1, &sub_weight[i0],
                  &sub_sig[i0], &sub_color[i0], stats);
  }
  // Each lane adds its reflection before its refraction, as a recursive tracer would.
  for (int i = 0; i < n; ++i) {
    const int k = lane[i];
    colors[k] += factor[i] * sub_color[i];
    const uint32_t tag = i < nrefl ? 0x5245464cu : 0x52465241u;  // "REFL", "RFRA"
    signatures[k] =
        MixSignature(Mix64(signatures[k]) ^ sub_sig[i], tag, static_cast<uint32_t>(depth));
  }
}

template <Isa I>
void WhittedIntegrator::TracePrimaryBatch(const Ray* rays, const SampleKey* keys, int count,
                                          Hit* hits, uint64_t* signatures, RGB* colors,
                                          RayStats* stats) const {
  IntersectBatch<I>(rays, count, hits, nullptr);
  stats->primary += static_cast<uint64_t>(count);
  // Without a sampled effect no ray reads its key, and none is carried down.
  ShadeBatch<I>(rays, sampled_ ? keys : nullptr, hits, count, 1, nullptr, signatures, colors,
                stats);
}

template void WhittedIntegrator::TracePrimaryBatch<ROWTRACE_RENDER_ISA>(const Ray*,
                                                                        const SampleKey*, int, Hit*,
                                                                        uint64_t*, RGB*,
                                                                        RayStats*) const;

}  // namespace rowtrace
