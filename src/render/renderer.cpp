#include "render/renderer.h"

#include <pmmintrin.h>
#include <tbb/task_scheduler_observer.h>
#include <xmmintrin.h>

#include <cmath>
#include <cstdio>

#include "core/hash_rng.h"

namespace rowtrace {

namespace {

int SqrtExact(int n) {
  int r = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n))));
  return r * r == n ? r : 0;
}

uint64_t MixSignature(uint64_t signature, uint32_t object, uint32_t branch) {
  return Mix64(signature ^ ((static_cast<uint64_t>(branch) << 32) | object));
}

RGB PigmentAt(const Pigment& p, const Vec3f& pos) {
  if (!p.checker_other) return p.color;
  // A small bias keeps surfaces lying exactly on a cell boundary (a floor at y = 0) on one
  // side of it despite rounding in the hit point.
  constexpr float kBias = 1e-4f;
  const float inv = 1.0f / p.cell;
  const long long cx = static_cast<long long>(std::floor(pos.x * inv + kBias));
  const long long cy = static_cast<long long>(std::floor(pos.y * inv + kBias));
  const long long cz = static_cast<long long>(std::floor(pos.z * inv + kBias));
  return ((cx + cy + cz) & 1) == 0 ? p.color : *p.checker_other;
}

}  // namespace

Renderer::Renderer(const Scene& scene, const Accel& accel, const RenderSettings& settings)
    : scene_(scene), accel_(accel), settings_(settings),
      camera_(scene.camera, settings.width, settings.height),
      grid_(SqrtExact(settings.samples_per_pixel)) {
  const Bounds3f b = scene.Bounds();
  float extent = 1;
  if (!b.Empty()) {
    extent = std::max({std::abs(b.lo.x), std::abs(b.lo.y), std::abs(b.lo.z), std::abs(b.hi.x),
                       std::abs(b.hi.y), std::abs(b.hi.z), 1.0f});
  }
  // Secondary rays start this far off the surface, to clear rounding in the hit point.
  scene_epsilon_ = 2e-5f * extent;
}

RGB Renderer::SanitizeSample(RGB c, int x, int y) const {
  if (c.IsFinite()) return c;
  if (non_finite_.fetch_add(1) == 0) {
    std::fprintf(stderr,
                 "warning: non-finite radiance at pixel (%d, %d), set to black "
                 "(reproduce with --size %dx%d and --seed %llu)\n",
                 x, y, settings_.width, settings_.height,
                 static_cast<unsigned long long>(settings_.seed));
  }
  return RGB(0);
}

RGB Renderer::Trace(const Ray& ray, int depth, uint64_t* signature, RayStats* stats) const {
  Hit hit;
  accel_.Intersect(ray, &hit);
  return Shade(ray, hit, depth, signature, stats);
}

RGB Renderer::Shade(const Ray& ray, const Hit& hit, int depth, uint64_t* signature,
                    RayStats* stats) const {
  *signature = MixSignature(*signature, hit.object, static_cast<uint32_t>(depth));
  if (!hit.valid()) return scene_.background;

  const Material& m = scene_.materials[hit.material];
  const Vec3f dir = Normalize(ray.dir);
  Vec3f p = ray.org + ray.dir * hit.t;

  // Geometric normal, and the shading normal (smooth for spheres and normal-carrying meshes).
  Vec3f ng = Normalize(hit.geometric_normal);
  Vec3f n = ng;
  const uint32_t nspheres = static_cast<uint32_t>(scene_.spheres.size());
  const uint32_t mesh_base = nspheres + static_cast<uint32_t>(scene_.cones.size());
  if (hit.object < nspheres) {
    const Sphere& s = scene_.spheres[hit.object];
    n = Normalize(p - s.center);
    ng = n;
    p = s.center + n * s.radius;  // back onto the surface: far rays carry float error in t
  } else if (hit.object >= mesh_base) {
    const TriangleMesh& mesh = scene_.meshes[hit.object - mesh_base];
    if (!mesh.normals.empty()) {
      const uint32_t* tri = &mesh.indices[3 * static_cast<size_t>(hit.primitive)];
      const float w = 1.0f - hit.u - hit.v;
      n = Normalize(mesh.normals[tri[0]] * w + mesh.normals[tri[1]] * hit.u +
                    mesh.normals[tri[2]] * hit.v);
    }
  }
  // Face both normals towards the incoming ray; remember which side we came from.
  const bool entering = Dot(dir, ng) < 0;
  if (!entering) ng = -ng;
  if (Dot(n, ng) < 0) n = -n;

  const RGB pigment = PigmentAt(m.pigment, p);
  RGB color = m.ambient * scene_.ambient * pigment;
  // The hit point's error grows with the distance travelled; so does the offset.
  const float epsilon = scene_epsilon_ + 1e-6f * hit.t * Length(ray.dir);
  const Vec3f off_front = p + ng * epsilon;
  const Vec3f view = -dir;

  for (const PointLight& light : scene_.lights) {
    Vec3f to_light = light.position - p;
    const float dist = Length(to_light);
    to_light = to_light * (1.0f / dist);
    const float n_dot_l = Dot(n, to_light);
    // No shadow ray where the surface faces away from the light (the SPD protocol).
    if (n_dot_l <= 0 || Dot(ng, to_light) <= 0) continue;
    ++stats->shadow;
    const RGB passed = accel_.Transmittance(Ray{off_front, to_light, 0.0f, dist - epsilon});
    if (passed.IsBlack()) continue;
    RGB local = (m.diffuse * n_dot_l) * pigment;
    if (m.specular > 0) {
      const float r_dot_v = Dot(Reflect(-to_light, n), view);
      if (r_dot_v > 0) local += RGB(m.specular * std::pow(r_dot_v, m.shininess));
    }
    color += light.color * passed * local;
  }

  if (depth >= settings_.max_depth) return color;

  RGB kr = m.reflection;
  RGB kt = m.transmission;
  Vec3f refracted;
  bool has_refraction = false;
  if (m.Transmissive()) {
    const float eta_i = entering ? 1.0f : m.ior;
    const float eta_t = entering ? m.ior : 1.0f;
    has_refraction = Refract(dir, n, eta_i / eta_t, &refracted);
    if (m.fresnel) {
      const float f = has_refraction ? FresnelDielectric(-Dot(dir, n), eta_i, eta_t) : 1.0f;
      kr = RGB(std::max(kr.r, f), std::max(kr.g, f), std::max(kr.b, f));
      kt = kt * (RGB(1) - kr);
    } else if (!has_refraction) {
      kr += kt;  // total internal reflection: what would have been transmitted is reflected
    }
    if (!has_refraction) kt = RGB(0);
  }

  if (!kr.IsBlack()) {
    Vec3f rdir = Reflect(dir, n);
    if (Dot(rdir, ng) <= 0) rdir = Reflect(dir, ng);  // smooth normals can point it inside
    ++stats->secondary;
    uint64_t sig = *signature;
    color += kr * Trace(Ray{off_front, rdir, 0.0f, INFINITY}, depth + 1, &sig, stats);
    *signature = MixSignature(sig, 0x5245464cu, static_cast<uint32_t>(depth));  // "REFL"
  }
  if (!kt.IsBlack() && has_refraction) {
    ++stats->secondary;
    uint64_t sig = *signature;
    const Vec3f off_back = p - ng * epsilon;
    color += kt * Trace(Ray{off_back, refracted, 0.0f, INFINITY}, depth + 1, &sig, stats);
    *signature = MixSignature(sig, 0x52465241u, static_cast<uint32_t>(depth));  // "RFRA"
  }
  return color;
}

void Renderer::TracePixels(int y, const int* xs, int count, PixelResult* out,
                           RayStats* stats) const {
  const int spp = settings_.samples_per_pixel;
  const float inv_spp = 1.0f / static_cast<float>(spp);
  // Samples go to the intersector in packets, in (pixel, sample) order; each pixel's sum is
  // taken in sample order, so grouping never changes a result.
  Ray rays[kPacketSize];
  Hit hits[kPacketSize];
  int owner[kPacketSize];
  for (int i = 0; i < count; ++i) out[i] = PixelResult{};

  const long total = static_cast<long>(count) * spp;
  long next = 0;
  while (next < total) {
    const int n = static_cast<int>(std::min<long>(kPacketSize, total - next));
    for (int k = 0; k < n; ++k) {
      const long idx = next + k;
      const int pi = static_cast<int>(idx / spp);
      const int s = static_cast<int>(idx % spp);
      const int x = xs[pi];
      const SampleOffset o = StratifiedSample(static_cast<uint32_t>(x), static_cast<uint32_t>(y),
                                              static_cast<uint32_t>(s),
                                              static_cast<uint32_t>(grid_), settings_.seed);
      rays[k] = camera_.GenerateRay(static_cast<float>(x) + o.dx, static_cast<float>(y) + o.dy);
      owner[k] = pi;
    }
    accel_.IntersectPacket(rays, n, hits);
    stats->primary += static_cast<uint64_t>(n);
    for (int k = 0; k < n; ++k) {
      PixelResult& px = out[owner[k]];
      const int s = static_cast<int>((next + k) % spp);
      uint64_t sig = 0;
      const RGB c = SanitizeSample(Shade(rays[k], hits[k], 1, &sig, stats), xs[owner[k]], y);
      if (s == 0) {
        px.color = c;
        px.signature = sig;
        px.object = hits[k].object;
        px.material = hits[k].material;
        if (hits[k].valid()) {
          Vec3f ng = Normalize(hits[k].geometric_normal);
          if (Dot(ng, rays[k].dir) > 0) ng = -ng;
          px.normal = ng;
        }
      } else {
        px.color += c;
        if (sig != px.signature) px.signature = kMixedSignature;
      }
    }
    next += n;
  }
  if (spp > 1)
    for (int i = 0; i < count; ++i) out[i].color *= inv_spp;
}

PixelResult Renderer::TracePixel(int x, int y, RayStats* stats) const {
  PixelResult r;
  TracePixels(y, &x, 1, &r, stats);
  return r;
}

// ---- flush-to-zero in every worker thread ----

namespace {

class FloatModeObserver : public tbb::task_scheduler_observer {
 public:
  FloatModeObserver() { observe(true); }
  ~FloatModeObserver() override { observe(false); }
  void on_scheduler_entry(bool) override {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
  }
};

}  // namespace

struct FloatModeGuard::Impl {
  FloatModeObserver observer;
};

FloatModeGuard::FloatModeGuard() : impl_(new Impl) {
  _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
  _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
}

FloatModeGuard::~FloatModeGuard() { delete impl_; }

}  // namespace rowtrace
