#include "render/tachyon.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/hash_rng.h"
#include "render/render_internal.h"
#include "render/specular_power.h"

namespace rowtrace {
namespace {

// Below this a light's share, a highlight or a coefficient is dropped, as Tachyon does.
constexpr float kMinContribution = 0.001959f;
// Shadow rays of directional lights, and ambient occlusion's, reach this far.
constexpr float kFar = 1e18f;
// Rays leave a surface this much of its point's magnitude off it (and triangles' own pass).
constexpr float kOffsetPerMagnitude = 4e-6f;

uint64_t MixSignature(uint64_t signature, uint32_t object, uint32_t branch) {
  return Mix64(signature ^ ((static_cast<uint64_t>(branch) << 32) | object));
}

// Tachyon's generator for its ambient occlusion's directions (Marsaglia's KISS of 1993).
class Kiss93 {
 public:
  uint32_t Next() {
    x_ = x_ * 69069u + 1u;
    y_ ^= y_ << 13;
    y_ ^= y_ >> 17;
    y_ ^= y_ << 5;
    const uint32_t k = (z_ >> 2) + (w_ >> 3) + (c_ >> 2);
    const uint32_t m = w_ + w_ + z_ + c_;
    z_ = w_;
    w_ = m;
    c_ = k >> 30;
    return x_ + y_ + w_;
  }
  float Unit() { return static_cast<float>(Next() / 4294967296.0); }
  // A direction uniform on the sphere, by rejection from the cube.
  Vec3f Direction() {
    for (;;) {
      const float dx = Unit() - 0.5f, dy = Unit() - 0.5f, dz = Unit() - 0.5f;
      const float len2 = dx * dx + dy * dy + dz * dz;
      if (len2 <= 0.25f && len2 > 0) {
        const float len = std::sqrt(len2);
        return Vec3f(dx / len, dy / len, dz / len);
      }
    }
  }

 private:
  uint32_t x_ = 1, y_ = 2, z_ = 4, w_ = 8, c_ = 0;
};

float MaxAbs(const Vec3f& p) { return std::max({std::abs(p.x), std::abs(p.y), std::abs(p.z)}); }

// Tachyon's display value as linear light: its 8-bit file truncates c 255 (a float
// product), so the byte b is taken as Tachyon takes it, and the fraction past b placed
// strictly inside b's bin of the sRGB code, which the rest of the pipeline rounds back to
// b. Colours on a bin's edge (0.2, the background of many a scene) are exact so. Within a
// bin the curve is taken as straight; its ends come from SpecularPower, whose bits do not
// depend on the CPU as libm's do.
struct DisplayBins {
  float low[256], high[256];  // the linear light 0.499 of a step inside each bin's ends
  DisplayBins() {
    auto linear = [](float w) {
      if (!(w > 0)) return 0.0f;
      return w <= 0.04045f ? w / 12.92f : SpecularPower((w + 0.055f) / 1.055f, 2.4f);
    };
    for (int b = 0; b < 256; ++b) {
      low[b] = linear((static_cast<float>(b) - 0.499f) / 255.0f);
      high[b] = linear((static_cast<float>(b) + 0.499f) / 255.0f);
    }
  }
};

RGB DisplayToLinear(const RGB& c) {
  static const DisplayBins bins;
  auto one = [](float v) {
    const float scaled = std::clamp(v, 0.0f, 1.0f) * 255.0f;
    const float byte = std::floor(scaled);
    const int b = static_cast<int>(byte);
    return bins.low[b] + (bins.high[b] - bins.low[b]) * (scaled - byte);
  };
  return RGB(one(c.r), one(c.g), one(c.b));
}

}  // namespace

struct TachyonIntegrator::Surface {
  Vec3f p, n, d;  // the point, its normal facing the ray, the ray's unit direction
  float t = 0;    // the distance along the ray
  float eps = 0;
  RGB color;  // the texture's colour there
  const Material* m = nullptr;
  LeftTriangle left;
  double path = 0;  // the path travelled to the point
};

TachyonIntegrator::TachyonIntegrator(const Scene& scene, const Accel& accel,
                                     const RenderSettings& settings)
    : scene_(scene),
      accel_(accel),
      max_depth_(settings.max_depth),
      min_weight_(settings.min_weight),
      occlusion_(OcclusionOf(scene, settings)),
      adaptive_(settings.adaptive_max > 0),
      textures_(scene) {
  view_ = Normalize(scene.camera.look_at - scene.camera.eye);
  // The same directions for every pixel, as Tachyon's generator restarts at each pixel; a
  // deeper hit, and the pixel's next sample, take the next ones, as Tachyon's carries on
  // down the ray tree and on to the pixel's next sample. (Tachyon's next sample starts
  // where the last one's tree left off; here each level has its place, so that a sample's
  // directions do not hang on what its ray tree met.)
  const size_t n = static_cast<size_t>(occlusion_.samples);
  if (n > 0) {
    const size_t per_sample = n * static_cast<size_t>(std::max(1, max_depth_));
    const size_t samples =
        static_cast<size_t>(std::max({1, settings.samples_per_pixel, settings.adaptive_max + 4}));
    constexpr size_t kMaxDirections = size_t{1} << 20;  // 12 MB
    const size_t kept = std::max<size_t>(1, std::min(samples, kMaxDirections / per_sample));
    Kiss93 kiss;
    ao_dirs_.resize(per_sample * kept);
    for (Vec3f& d : ao_dirs_) d = kiss.Direction();
  }
}

void TachyonIntegrator::Intersect(const Ray* rays, int count, Hit* hits,
                                  const LeftTriangle* left) const {
  for (int i0 = 0; i0 < count; i0 += kPacketSize)
    accel_.IntersectPacket(rays + i0, std::min(kPacketSize, count - i0), hits + i0,
                           left ? left + i0 : nullptr);
}

void TachyonIntegrator::TracePrimary(const Ray* rays, const SampleKey* keys, int count, Hit* hits,
                                     uint64_t* signatures, RGB* colors, RayStats* stats) const {
  DCHECK_LE(count, kShadeBatch);
  Intersect(rays, count, hits, nullptr);
  stats->primary += static_cast<uint64_t>(count);
  BatchArray<RayState, kShadeBatch> states;
  for (int k = 0; k < count; ++k) {
    states[k] = RayState{};
    states[k].surfaces = scene_.look.trans_max_surfaces;
    states[k].sample = keys[k].sample;
  }
  Shade(rays, hits, states, count, 1, signatures, colors, stats);
  for (int k = 0; k < count; ++k) colors[k] = DisplayToLinear(colors[k]);
}

RGB TachyonIntegrator::Background(const Ray& ray) const {
  const TachyonLook& look = scene_.look;
  if (look.sky == SkyKind::kSolid) return scene_.background;
  const Vec3f at = look.sky == SkyKind::kSphere ? Normalize(ray.dir) : ray.org;
  const float span = look.sky_top - look.sky_bottom;
  const float val =
      std::clamp(span != 0 ? (Dot(at, look.sky_up) - look.sky_bottom) / span : 0.0f, 0.0f, 1.0f);
  return look.sky_top_color * val + look.sky_bottom_color * (1 - val);
}

RGB TachyonIntegrator::Fog(const Ray& ray, const RayState& state, float t, RGB color) const {
  const TachyonLook& look = scene_.look;
  if (look.fog == FogKind::kNone) return color;
  // VMD's fog reads a camera ray's depth along the view; Tachyon's own, the distance.
  const float r = look.fog_vmd && state.primary ? t * Dot(Normalize(ray.dir), view_) : t;
  float f = 1;
  switch (look.fog) {
    case FogKind::kLinear:
      f = (look.fog_end - r) / (look.fog_end - look.fog_start);
      break;
    case FogKind::kExp:
      f = std::exp(-look.fog_density * (r - look.fog_start));
      break;
    case FogKind::kExp2: {
      const float x = look.fog_density * (r - look.fog_start);
      f = std::exp(-x * x);
      break;
    }
    case FogKind::kNone:
      break;
  }
  f = std::clamp(f, 0.0f, 1.0f);
  return color * f + look.fog_color * (1 - f);
}

void TachyonIntegrator::SetUp(const Ray& ray, const Hit& hit, const RayState& state,
                              Surface* s) const {
  const float dir_length = Length(ray.dir);
  s->d = ray.dir / dir_length;
  s->t = hit.t * dir_length;
  s->p = ray.org + ray.dir * hit.t;
  s->path = state.path + s->t;
  s->m = &scene_.materials[hit.material];
  s->left = LeftTriangle{};
  RGB base = s->m->pigment.color;
  const uint32_t mesh_base = scene_.FirstMeshObject(), disc_base = scene_.FirstDiscObject();
  Vec3f n;
  bool faced = false;
  if (hit.object < scene_.FirstConeObject()) {
    const Sphere& sp = scene_.spheres[hit.object];
    n = Normalize(s->p - sp.center);
  } else if (hit.object >= mesh_base && hit.object < disc_base) {
    const TriangleMesh& mesh = scene_.meshes[hit.object - mesh_base];
    const uint32_t* tri = &mesh.indices[3 * static_cast<size_t>(hit.primitive)];
    s->p = OntoPlane(s->p, mesh.positions[tri[0]], hit.geometric_normal);
    s->left = LeftTriangle{hit.object, hit.primitive};
    const Vec3f g = Cross(mesh.positions[tri[1]] - mesh.positions[tri[0]],
                          mesh.positions[tri[2]] - mesh.positions[tri[0]]);
    const float w = 1.0f - hit.u - hit.v;
    if (!mesh.normals.empty()) {
      // Tachyon's smooth triangles face by their winding: the vertex normals as given,
      // turned only where the ray meets the triangle's back.
      n = Normalize(mesh.normals[tri[0]] * w + mesh.normals[tri[1]] * hit.u +
                    mesh.normals[tri[2]] * hit.v);
      if (!IsFinite(n)) n = Normalize(g);
      if (Dot(g, s->d) > 0) n = -n;
      faced = true;
    } else {
      n = Normalize(g);
    }
    if (!mesh.colors.empty())
      base = mesh.colors[tri[0]] * w + mesh.colors[tri[1]] * hit.u + mesh.colors[tri[2]] * hit.v;
  } else if (hit.object >= scene_.FirstBoxObject()) {
    // Tachyon's box normal: the axis (or axes) along which the point lies furthest from the
    // box's centre, whatever the box's proportions (wrong over most of a flat box's faces,
    // and Tachyon's images show it).
    const Box& b = scene_.boxes[hit.object - scene_.FirstBoxObject()];
    const Vec3f v = s->p - (b.min + b.max) * 0.5f;
    const float most = MaxAbs(v);
    n = Normalize(Vec3f(std::abs(v.x) == most ? v.x : 0, std::abs(v.y) == most ? v.y : 0,
                        std::abs(v.z) == most ? v.z : 0));
    if (!IsFinite(n)) n = Normalize(hit.geometric_normal);
  } else {
    n = Normalize(hit.geometric_normal);  // cones and discs
  }
  if (!faced && Dot(n, s->d) > 0) n = -n;
  s->n = n;
  s->eps = kOffsetPerMagnitude * MaxAbs(s->p) + 1e-6f * s->t;
  s->color = textures_.ColorAt(*s->m, s->p, s->path, base);
}

void TachyonIntegrator::DirectLight(const Surface* surf, int count, RGB* diffuse, RGB* highlight,
                                    RayStats* stats) const {
  const TachyonLook& look = scene_.look;
  const bool shadows = look.shader == TachyonShader::kFull;
  for (int k = 0; k < count; ++k) diffuse[k] = highlight[k] = RGB(0);
  // Tachyon walks its lights from the last defined: the sums round as its do.
  for (int li = static_cast<int>(scene_.lights.size()) - 1; li >= 0; --li) {
    const Light& light = scene_.lights[static_cast<size_t>(li)];
    BatchArray<Ray, kShadeBatch> shadow;
    BatchArray<LeftTriangle, kShadeBatch> left;
    BatchArray<float, kShadeBatch> share;
    BatchArray<Vec3f, kShadeBatch> to_light;
    int lane[kShadeBatch];
    int n = 0;
    for (int k = 0; k < count; ++k) {
      const Surface& s = surf[k];
      if (!s.m || !(s.m->diffuse > kMinContribution || s.m->specular > kMinContribution)) continue;
      Vec3f l;
      float dist;
      if (light.kind == LightKind::kDirectional) {
        l = -light.direction;
        dist = kFar;
      } else {
        const Vec3f v = light.position - s.p;
        dist = Length(v) + 1e-9f;
        l = v / dist;
      }
      float i = Dot(s.n, l);
      if (light.kind != LightKind::kDirectional) {
        const auto& a = light.attenuation;
        i /= a[0] + (a[1] + a[2] * dist) * dist;
        if (light.kind == LightKind::kSpot) {
          const float angle = std::acos(std::clamp(-Dot(light.direction, l), -1.0f, 1.0f));
          if (angle > light.spot_outer)
            i = 0;
          else if (angle > light.spot_inner)
            i *= 1 - (angle - light.spot_inner) / (light.spot_outer - light.spot_inner);
        }
      }
      i *= look.light_scale;
      if (!(i > kMinContribution)) continue;
      shadow[n] = Ray{s.p, l, s.eps, dist - s.eps};
      left[n] = s.left;
      share[n] = i;
      to_light[n] = l;
      lane[n++] = k;
    }
    if (n == 0) continue;
    BatchArray<RGB, kShadeBatch> passed;
    if (shadows) {
      stats->shadow += static_cast<uint64_t>(n);
      for (int i0 = 0; i0 < n; i0 += kPacketSize)
        accel_.TransmittancePacket(shadow + i0, std::min(kPacketSize, n - i0), passed + i0,
                                   left + i0);
    } else {
      for (int i = 0; i < n; ++i) passed[i] = RGB(1);
    }
    for (int i = 0; i < n; ++i) {
      if (passed[i].IsBlack()) continue;
      const Surface& s = surf[lane[i]];
      diffuse[lane[i]] += light.color * passed[i] * share[i];
      const Material& m = *s.m;
      if (!(m.specular > kMinContribution)) continue;
      // Blinn's, H unnormalised for the test; undimmed by distance, spot or shadow filter.
      const Vec3f h = to_light[i] - s.d;
      const float c = Dot(s.n, h);
      if (!(c > kMinContribution)) continue;
      const float power = SpecularPower(c / Length(h), m.shininess) * look.light_scale * m.specular;
      highlight[lane[i]] += (m.phong_metal ? s.color : light.color) * power;
    }
  }
}

void TachyonIntegrator::Occlusion(const Surface* surf, const RayState* states, int count, int level,
                                  RGB* ambient, RayStats* stats) const {
  const int samples = occlusion_.samples;
  const size_t per_sample =
      static_cast<size_t>(samples) * static_cast<size_t>(std::max(1, max_depth_));
  const size_t level_offset =
      static_cast<size_t>(std::min(level - 1, std::max(0, max_depth_ - 1))) *
      static_cast<size_t>(samples);
  for (int k = 0; k < count; ++k) {
    // Under adaptive sampling a pixel's four corners take blocks 0 to 3, its own samples
    // the blocks after them.
    const uint32_t sample = states[k].sample;
    const size_t block = sample & SampleKey::kCornerSample ? size_t{sample & 3u}
                                                           : size_t{sample} + (adaptive_ ? 4 : 0);
    const size_t offset = block % (ao_dirs_.size() / per_sample) * per_sample + level_offset;
    ambient[k] = RGB(0);
    const Surface& s = surf[k];
    if (!s.m || s.m->emissive) continue;
    if (!(s.m->diffuse > kMinContribution || s.m->specular > kMinContribution)) continue;
    float inten = 0;
    for (int j0 = 0; j0 < samples; j0 += kPacketSize) {
      const int m = std::min(kPacketSize, samples - j0);
      Ray rays[kPacketSize];
      LeftTriangle left[kPacketSize];
      float cosines[kPacketSize];
      for (int j = 0; j < m; ++j) {
        Vec3f d = ao_dirs_[offset + static_cast<size_t>(j0 + j)];
        float c = Dot(s.n, d);
        if (c < 0) d = -d, c = -c;
        rays[j] = Ray{s.p, d, s.eps, occlusion_.distance < kFar ? occlusion_.distance : kFar};
        left[j] = s.left;
        cosines[j] = c;
      }
      RGB passed[kPacketSize];
      accel_.TransmittancePacket(rays, m, passed, left);
      for (int j = 0; j < m; ++j) inten += cosines[j] * passed[j].r;
    }
    stats->occlusion += static_cast<uint64_t>(samples);
    ambient[k] = scene_.look.ao_color * (inten * 2.0f / static_cast<float>(samples));
  }
}

void TachyonIntegrator::Shade(const Ray* rays, const Hit* hits, const RayState* states, int count,
                              int level, uint64_t* signatures, RGB* colors, RayStats* stats) const {
  const TachyonLook& look = scene_.look;
  BatchArray<Surface, kShadeBatch> surf;
  // Tachyon counts depth down from RAYDEPTH: at 1, a reflected or transmitted ray sees the
  // background, unscaled, without being cast.
  const bool last_level = max_depth_ - level + 1 <= 1;
  bool any_lit = false;
  for (int k = 0; k < count; ++k) {
    Surface& s = surf[k];
    s.m = nullptr;
    signatures[k] = MixSignature(0, hits[k].object, static_cast<uint32_t>(level));
    if (!hits[k].valid()) {
      if (look.shader == TachyonShader::kLowest) {
        colors[k] = RGB(0);
      } else {
        colors[k] = Background(rays[k]);
        if (look.fog != FogKind::kNone && !look.fog_vmd && look.shader != TachyonShader::kLow)
          colors[k] = Fog(rays[k], states[k], kFar, colors[k]);
      }
      continue;
    }
    SetUp(rays[k], hits[k], states[k], &s);
    const Material& m = *s.m;
    if (look.shader == TachyonShader::kLowest || m.emissive) {
      colors[k] = look.shader == TachyonShader::kLowest ? RGB(1) : s.color;
      s.m = nullptr;  // nothing more to add
      continue;
    }
    if (look.shader == TachyonShader::kLow) {
      colors[k] = textures_.ColorAt(m, s.p, 1e18, m.pigment.color);
      s.m = nullptr;
      continue;
    }
    any_lit = true;
  }
  BatchArray<RGB, kShadeBatch> diffuse, highlight, ambient;
  if (any_lit) {
    DirectLight(surf, count, diffuse, highlight, stats);
    if (occlusion_.samples > 0 && look.shader == TachyonShader::kFull)
      Occlusion(surf, states, count, level, ambient, stats);
    else
      for (int k = 0; k < count; ++k) ambient[k] = RGB(0);
  }
  // The surfaces' own light, and the rays that leave them: a mirror's, and a transparent
  // surface's straight on (with the invisible surfaces, past TRANS_MAX_SURFACES, passed).
  constexpr int kMax = 2 * kShadeBatch;
  BatchArray<Ray, kMax> sub;
  BatchArray<RayState, kMax> sub_state;
  BatchArray<LeftTriangle, kMax> sub_left;
  BatchArray<RGB, kMax> sub_factor;
  int sub_lane[kMax];
  bool sub_reflected[kMax];
  int nsub = 0;
  BatchArray<float, kShadeBatch> alpha;
  BatchArray<uint8_t, kShadeBatch> blends;    // 1: the surface's light scaled by its opacity
  BatchArray<uint8_t, kShadeBatch> fogged;    // a surface lit here, fogged at the end
  BatchArray<RGB, kShadeBatch> seen_through;  // at the last level: the background, unscaled
  for (int k = 0; k < count; ++k) {
    Surface& s = surf[k];
    blends[k] = fogged[k] = 0;
    seen_through[k] = RGB(0);
    if (!s.m) continue;
    const Material& m = *s.m;
    const float opacity = 1 - m.transmission.r;
    const float weight = states[k].weight;
    auto leave = [&](const Vec3f& dir, RGB factor, bool reflected) {
      if (last_level) {
        (reflected ? colors[k] : seen_through[k]) += Background(rays[k]);
        return;
      }
      if (!(weight * factor.MaxComponent() >= min_weight_)) return;
      RayState st = states[k];
      st.path = s.path;
      st.primary = false;
      st.weight = weight * factor.MaxComponent();
      if (!reflected) --st.surfaces;
      sub[nsub] = Ray{s.p, dir, s.eps, INFINITY};
      sub_state[nsub] = st;
      sub_left[nsub] = s.left;
      sub_factor[nsub] = factor;
      sub_reflected[nsub] = reflected;
      sub_lane[nsub++] = k;
    };
    if (opacity < 1 && states[k].surfaces < 1) {
      colors[k] = RGB(0);
      leave(s.d, RGB(1), false);
      continue;  // seen through, unshaded
    }
    fogged[k] = 1;
    float outline = 1;
    if (m.outline > 0) {
      float e = Dot(s.n, s.d);
      e = 1 - e * e;
      e = 1 - std::pow(e, (1 - m.outline_width) * 32);
      outline = (1 - m.outline) + e * m.outline;
    }
    const RGB light = (diffuse[k] + ambient[k]) * (m.diffuse * outline);
    colors[k] = s.color * (light + RGB(m.ambient));
    if (m.specular > kMinContribution) colors[k] += highlight[k];
    if (m.reflection.r > kMinContribution)
      leave(s.d - s.n * (2 * Dot(s.d, s.n)), m.reflection, true);
    alpha[k] = opacity;
    if (opacity < 1 - kMinContribution) {
      float a = opacity;
      if (look.trans_raster3d || m.raster3d) {
        const float c = 1 + std::cos(3.1415926f * (1 - a) * Dot(s.n, s.d));
        a = c * c / 4;
      }
      alpha[k] = a;
      blends[k] = look.trans_vmd ? 1 : 2;  // 2: add; 1: blend
      leave(s.d, RGB(1 - a), false);
    }
  }
  // One level down, in batches; then each lane adds what came back, as Tachyon's recursion
  // would: reflection, then the surface's opacity, then what shows through.
  BatchArray<RGB, kMax> sub_color;
  uint64_t sub_sig[kMax];
  if (nsub > 0) {
    stats->secondary += static_cast<uint64_t>(nsub);
    for (int i0 = 0; i0 < nsub; i0 += kShadeBatch) {
      const int m = std::min(int{kShadeBatch}, nsub - i0);
      BatchArray<Hit, kShadeBatch> sub_hits;
      Intersect(&sub[i0], m, sub_hits, &sub_left[i0]);
      Shade(&sub[i0], sub_hits, &sub_state[i0], m, level + 1, &sub_sig[i0], &sub_color[i0], stats);
    }
  }
  for (int i = 0; i < nsub; ++i)
    if (sub_reflected[i]) colors[sub_lane[i]] += sub_factor[i] * sub_color[i];
  for (int k = 0; k < count; ++k) {
    if (blends[k] == 1) colors[k] *= alpha[k];
    colors[k] += seen_through[k];
  }
  for (int i = 0; i < nsub; ++i) {
    const int k = sub_lane[i];
    if (!sub_reflected[i]) colors[k] += sub_factor[i] * sub_color[i];
    signatures[k] =
        MixSignature(Mix64(signatures[k]) ^ sub_sig[i],
                     sub_reflected[i] ? 0x5245464cu : 0x52465241u, static_cast<uint32_t>(level));
  }
  for (int k = 0; k < count; ++k)
    if (fogged[k]) colors[k] = Fog(rays[k], states[k], surf[k].t, colors[k]);
}

}  // namespace rowtrace
