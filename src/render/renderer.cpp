#include "render/renderer.h"

#include <pmmintrin.h>
#include <tbb/task_scheduler_observer.h>
#include <xmmintrin.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <new>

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

// An array left uninitialised. Rays, hits and colours zero themselves when constructed,
// and a batch's arrays (some 16 KB per shading call) were being cleared on every call;
// every element is written before it is read.
template <typename T, int N>
class Scratch {
 public:
  operator T*() { return std::launder(reinterpret_cast<T*>(storage_)); }

 private:
  alignas(T) std::byte storage_[sizeof(T) * N];
};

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

// A hit prepared for shading: the point, both normals facing the incoming ray.
struct Renderer::Surface {
  Vec3f p, n, ng, dir;
  bool entering;
  float epsilon;
  RGB pigment;
};

void Renderer::IntersectBatch(const Ray* rays, int count, Hit* hits) const {
  for (int i0 = 0; i0 < count; i0 += kPacketSize) {
    const int n = std::min(kPacketSize, count - i0);
    accel_.IntersectPacket(rays + i0, n, hits + i0);
    if (log_) log_->Add(RayLog::kClosest, rays + i0, n);
  }
}

void Renderer::ShadeBatch(const Ray* rays, const Hit* hits, int count, int depth, uint64_t* signatures,
                          RGB* colors, RayStats* stats) const {
  Scratch<Surface, kShadeBatch> surf;
  SetUpSurfaces(rays, hits, count, depth, signatures, surf, colors);
  AddDirectLight(hits, count, surf, colors, stats);
  if (depth >= settings_.max_depth) return;
  FollowSpecular(hits, count, depth, surf, signatures, colors, stats);
}

void Renderer::SetUpSurfaces(const Ray* rays, const Hit* hits, int count, int depth, uint64_t* signatures,
                             Surface* surf, RGB* colors) const {
  const uint32_t nspheres = static_cast<uint32_t>(scene_.spheres.size());
  const uint32_t mesh_base = nspheres + static_cast<uint32_t>(scene_.cones.size());
  for (int k = 0; k < count; ++k) {
    const Hit& hit = hits[k];
    signatures[k] = MixSignature(signatures[k], hit.object, static_cast<uint32_t>(depth));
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
    if (hit.object < nspheres) {
      const Sphere& sp = scene_.spheres[hit.object];
      s.n = Normalize(s.p - sp.center);
      s.ng = s.n;
      s.p = sp.center + s.n * sp.radius;  // back onto the surface: far rays carry float error in t
    } else {
      s.ng = Normalize(hit.geometric_normal);
      s.n = s.ng;
    }
    if (hit.object >= mesh_base) {
      const TriangleMesh& mesh = scene_.meshes[hit.object - mesh_base];
      if (!mesh.normals.empty()) {
        const uint32_t* tri = &mesh.indices[3 * static_cast<size_t>(hit.primitive)];
        const float w = 1.0f - hit.u - hit.v;
        s.n = Normalize(mesh.normals[tri[0]] * w + mesh.normals[tri[1]] * hit.u + mesh.normals[tri[2]] * hit.v);
      }
    }
    // Face both normals towards the incoming ray; remember which side we came from.
    s.entering = Dot(s.dir, s.ng) < 0;
    if (!s.entering) s.ng = -s.ng;
    if (Dot(s.n, s.ng) < 0) s.n = -s.n;
    // The hit point's error grows with the distance travelled; so does the offset.
    s.epsilon = scene_epsilon_ + 1e-6f * hit.t * dir_length;
    s.pigment = m.pigment.ColorAt(s.p);
    colors[k] = m.ambient * scene_.ambient * s.pigment;
  }
}

void Renderer::AddDirectLight(const Hit* hits, int count, const Surface* surf, RGB* colors,
                              RayStats* stats) const {
  // The batch's shadow rays to each light, packed into packets.
  for (const PointLight& light : scene_.lights) {
    Scratch<Ray, kShadeBatch> shadow;
    int lane[kShadeBatch];
    float n_dot_l[kShadeBatch];
    int n = 0;
    for (int k = 0; k < count; ++k) {
      if (!hits[k].valid()) continue;
      const Surface& s = surf[k];
      Vec3f to_light = light.position - s.p;
      const float dist = Length(to_light);
      to_light = to_light * (1.0f / dist);
      const float ndl = Dot(s.n, to_light);
      // No shadow ray where the surface faces away from the light (the SPD protocol).
      if (ndl <= 0 || Dot(s.ng, to_light) <= 0) continue;
      shadow[n] = Ray{s.p + s.ng * s.epsilon, to_light, 0.0f, dist - s.epsilon};
      n_dot_l[n] = ndl;
      lane[n++] = k;
    }
    if (n == 0) continue;
    stats->shadow += static_cast<uint64_t>(n);
    Scratch<RGB, kShadeBatch> passed;
    for (int i0 = 0; i0 < n; i0 += kPacketSize) {
      const int m = std::min(kPacketSize, n - i0);
      accel_.TransmittancePacket(shadow + i0, m, passed + i0);
      if (log_) log_->Add(RayLog::kShadow, shadow + i0, m);
    }
    for (int i = 0; i < n; ++i) {
      if (passed[i].IsBlack()) continue;
      const int k = lane[i];
      const Material& m = scene_.materials[hits[k].material];
      RGB local = (m.diffuse * n_dot_l[i]) * surf[k].pigment;
      if (m.specular > 0) {
        const float r_dot_v = -Dot(Reflect(-shadow[i].dir, surf[k].n), surf[k].dir);
        if (r_dot_v > 0) local += RGB(m.specular * std::pow(r_dot_v, m.shininess));
      }
      colors[k] += light.color * passed[i] * local;
    }
  }
}

void Renderer::FollowSpecular(const Hit* hits, int count, int depth, const Surface* surf, uint64_t* signatures,
                              RGB* colors, RayStats* stats) const {
  // Reflected and refracted rays, each kind packed into packets and shaded one level deeper.
  Scratch<Ray, kShadeBatch> reflected, refracted;
  Scratch<RGB, kShadeBatch> kr_of, kt_of;
  int refl_lane[kShadeBatch], refr_lane[kShadeBatch];
  int nrefl = 0, nrefr = 0;
  for (int k = 0; k < count; ++k) {
    if (!hits[k].valid()) continue;
    const Surface& s = surf[k];
    const Material::SpecularWeights w = scene_.materials[hits[k].material].SpecularAt(s.dir, s.n, s.entering);
    if (!w.reflect.IsBlack()) {
      Vec3f rdir = Reflect(s.dir, s.n);
      if (Dot(rdir, s.ng) <= 0) rdir = Reflect(s.dir, s.ng);  // smooth normals can point it inside
      reflected[nrefl] = Ray{s.p + s.ng * s.epsilon, rdir, 0.0f, INFINITY};
      kr_of[nrefl] = w.reflect;
      refl_lane[nrefl++] = k;
    }
    if (!w.transmit.IsBlack()) {
      refracted[nrefr] = Ray{s.p - s.ng * s.epsilon, w.refracted_dir, 0.0f, INFINITY};
      kt_of[nrefr] = w.transmit;
      refr_lane[nrefr++] = k;
    }
  }
  // Reflection before refraction for every lane, as a recursive tracer would add them.
  ShadeSecondary(reflected, kr_of, refl_lane, nrefl, 0x5245464cu, depth, signatures, colors, stats);  // "REFL"
  ShadeSecondary(refracted, kt_of, refr_lane, nrefr, 0x52465241u, depth, signatures, colors, stats);  // "RFRA"
}

void Renderer::ShadeSecondary(const Ray* sub, const RGB* weight, const int* lanes, int n, uint32_t tag, int depth,
                              uint64_t* signatures, RGB* colors, RayStats* stats) const {
  if (n == 0) return;
  stats->secondary += static_cast<uint64_t>(n);
  Scratch<Hit, kShadeBatch> sub_hits;
  IntersectBatch(sub, n, sub_hits);
  uint64_t sub_sig[kShadeBatch];
  Scratch<RGB, kShadeBatch> sub_color;
  for (int i = 0; i < n; ++i) sub_sig[i] = signatures[lanes[i]];
  ShadeBatch(sub, sub_hits, n, depth + 1, sub_sig, sub_color, stats);
  for (int i = 0; i < n; ++i) {
    colors[lanes[i]] += weight[i] * sub_color[i];
    signatures[lanes[i]] = MixSignature(sub_sig[i], tag, static_cast<uint32_t>(depth));
  }
}

void Renderer::TracePixels(int y, const int* xs, int count, PixelResult* out, RayStats* stats,
                           FirstSample* first) const {
  const int spp = settings_.samples_per_pixel;
  const float inv_spp = 1.0f / static_cast<float>(spp);
  // Samples go to the intersector in packets, in (pixel, sample) order; each pixel's sum is
  // taken in sample order, so grouping never changes a result.
  Scratch<Ray, kShadeBatch> rays;
  Scratch<Hit, kShadeBatch> hits;
  int owner[kShadeBatch];
  for (int i = 0; i < count; ++i) out[i] = PixelResult{};

  const long total = static_cast<long>(count) * spp;
  long next = 0;
  // Cursor over (pixel, sample) pairs, carried from one packet to the next.
  int pixel = 0, sample = 0;
  int cell_x = 0, cell_y = 0;  // the sample's stratum: (sample % grid_, sample / grid_)
  uint64_t pixel_hash = count > 0 ? PixelHash(static_cast<uint32_t>(xs[0]), static_cast<uint32_t>(y), settings_.seed) : 0;
  int sample_of[kShadeBatch];
  while (next < total) {
    const int n = static_cast<int>(std::min<long>(kShadeBatch, total - next));
    for (int k = 0; k < n; ++k) {
      const int x = xs[pixel];
      const SampleOffset o = StratifiedSampleInCell(pixel_hash, static_cast<uint32_t>(sample), static_cast<uint32_t>(cell_x),
                                                    static_cast<uint32_t>(cell_y), static_cast<uint32_t>(grid_));
      rays[k] = camera_.GenerateRay(static_cast<float>(x) + o.dx, static_cast<float>(y) + o.dy);
      owner[k] = pixel;
      sample_of[k] = sample;
      if (++cell_x == grid_) {
        cell_x = 0;
        ++cell_y;
      }
      if (++sample == spp && pixel + 1 < count) {
        sample = 0;
        cell_x = cell_y = 0;
        ++pixel;
        pixel_hash = PixelHash(static_cast<uint32_t>(xs[pixel]), static_cast<uint32_t>(y), settings_.seed);
      }
    }
    IntersectBatch(rays, n, hits);
    stats->primary += static_cast<uint64_t>(n);
    uint64_t sigs[kShadeBatch] = {};
    Scratch<RGB, kShadeBatch> colors;
    ShadeBatch(rays, hits, n, 1, sigs, colors, stats);
    for (int k = 0; k < n; ++k) {
      PixelResult& px = out[owner[k]];
      const RGB c = SanitizeSample(colors[k], xs[owner[k]], y);
      if (sample_of[k] == 0) {
        if (first) first[owner[k]] = FirstSample{rays[k], hits[k]};
        px.color = c;
        px.signature = sigs[k];
        px.object = hits[k].object;
        px.material = hits[k].material;
        if (hits[k].valid()) {
          Vec3f ng = Normalize(hits[k].geometric_normal);
          if (Dot(ng, rays[k].dir) > 0) ng = -ng;
          px.normal = ng;
        }
      } else {
        px.color += c;
        if (sigs[k] != px.signature) px.signature = kMixedSignature;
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
