#include "render/tachyon_textures.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include "core/hash_rng.h"

namespace rowtrace {
namespace {

constexpr double kTwoPi = 6.28318531;  // Tachyon's own constants
constexpr double kTachyonPi = 3.1415926;

// The 28^3 table Tachyon fills at start-up from its generator seeded 1234567, each entry
// of the last layer on every axis a copy of the first (the draw still taken).
const std::array<int16_t, 28 * 28 * 28>& NoiseTable() {
  static const std::array<int16_t, 28 * 28 * 28> table = [] {
    std::array<int16_t, 28 * 28 * 28> t{};
    uint32_t s = 1234567;
    auto at = [&](int x, int y, int z) -> int16_t& { return t[(x * 28 + y) * 28 + z]; };
    for (int x = 0; x < 28; ++x)
      for (int y = 0; y < 28; ++y)
        for (int z = 0; z < 28; ++z) {
          s *= 1099087573u;
          at(x, y, z) = static_cast<int16_t>((s / 4294967296.0) * 12000.0);
          at(x, y, z) = at(x == 27 ? 0 : x, y == 27 ? 0 : y, z == 27 ? 0 : z);
        }
    return t;
  }();
  return table;
}

// The checker colours of TEXFUNC 1 and 6.
const RGB kCheckerOdd(1, 0.2f, 0), kCheckerEven(0, 0.2f, 1);

// u wrapped into [0, 1) as Tachyon does: its fraction, negatives moved up by one.
double Wrap(double u) {
  u -= static_cast<int>(u);
  return u < 0 ? u + 1 : u;
}

}  // namespace

int TachyonNoise(double x, double y, double z) {
  const auto& t = NoiseTable();
  x = std::abs(x), y = std::abs(y), z = std::abs(z);
  const int ix = static_cast<int>(x) % 28, iy = static_cast<int>(y) % 28,
            iz = static_cast<int>(z) % 28;
  const double ox = x - static_cast<int>(x), oy = y - static_cast<int>(y),
               oz = z - static_cast<int>(z);
  // Tachyon indexes the table flat: a corner past a row runs into the next one, and past the
  // table reads zeros.
  auto corner = [&](int a, int b, int c) -> int {
    const int i = ((ix + a) * 28 + (iy + b)) * 28 + (iz + c);
    return i < static_cast<int>(t.size()) ? t[static_cast<size_t>(i)] : 0;
  };
  const int p000 = corner(0, 0, 0), p001 = corner(0, 0, 1), p010 = corner(0, 1, 0),
            p011 = corner(0, 1, 1), p100 = corner(1, 0, 0), p101 = corner(1, 0, 1),
            p110 = corner(1, 1, 0), p111 = corner(1, 1, 1);
  const int p00 = static_cast<int>((p100 - p000) * ox) + p000;
  const int p01 = static_cast<int>((p101 - p001) * ox) + p001;
  const int p10 = static_cast<int>((p110 - p010) * ox) + p010;
  const int p11 = static_cast<int>((p111 - p011) * ox) + p011;
  const int p0 = static_cast<int>((p10 - p00) * oy) + p00;
  const int p1 = static_cast<int>((p11 - p01) * oy) + p01;
  return static_cast<int>((p1 - p0) * oz) + p0;
}

TachyonImage::TachyonImage(const Texture& texture) {
  Level l{texture.width, texture.height, texture.depth, {}};
  const size_t texels = static_cast<size_t>(l.width) * l.height * l.depth;
  l.rgb.resize(3 * texels);
  for (size_t i = 0; i < texels; ++i)
    for (int c = 0; c < 3; ++c) l.rgb[3 * i + c] = texture.rgba[4 * i + c];
  levels_.push_back(std::move(l));
  if (texture.depth > 1) return;  // a volume has its one level
  auto bits = [](int n) {
    int b = 0;
    for (; n > 0; n >>= 1) ++b;
    return b;
  };
  const int count = std::max(bits(texture.width), bits(texture.height));
  while (static_cast<int>(levels_.size()) < count) {
    const Level& a = levels_.back();
    Level b{std::max(1, a.width >> 1), std::max(1, a.height >> 1), 1, {}};
    b.rgb.resize(3 * static_cast<size_t>(b.width) * b.height);
    auto texel = [&](int x, int y, int c) {
      return static_cast<int>(a.rgb[3 * (static_cast<size_t>(y) * a.width + x) + c]);
    };
    for (int y = 0; y < b.height; ++y)
      for (int x = 0; x < b.width; ++x)
        for (int c = 0; c < 3; ++c) {
          int v;
          if (a.width > 1 && a.height > 1)
            v = (texel(2 * x, 2 * y, c) + texel(2 * x + 1, 2 * y, c) + texel(2 * x, 2 * y + 1, c) +
                 texel(2 * x + 1, 2 * y + 1, c)) >>
                2;
          else if (a.width > 1)
            v = (texel(2 * x, y, c) + texel(2 * x + 1, y, c)) >> 1;
          else
            v = (texel(x, 2 * y, c) + texel(x, 2 * y + 1, c)) >> 1;
          b.rgb[3 * (static_cast<size_t>(y) * b.width + x) + c] = static_cast<uint8_t>(v);
        }
    levels_.push_back(std::move(b));
  }
}

RGB TachyonImage::Bilinear(const Level& l, double u, double v, double w) const {
  const double x = (l.width - 1) * u, y = (l.height - 1) * v, z = (l.depth - 1) * w;
  const int ix = static_cast<int>(x), iy = static_cast<int>(y), iz = static_cast<int>(z);
  const double fx = x - ix, fy = y - iy, fz = z - iz;
  const int nx = l.width > 1 ? 1 : 0, ny = l.height > 1 ? 1 : 0, nz = l.depth > 1 ? 1 : 0;
  auto texel = [&](int a, int b, int c, int ch) {
    const size_t i = (static_cast<size_t>(iz + c) * l.height + (iy + b)) * l.width + (ix + a);
    return static_cast<double>(l.rgb[3 * i + static_cast<size_t>(ch)]);
  };
  double out[3];
  for (int ch = 0; ch < 3; ++ch) {
    auto plane = [&](int c) {
      const double lo = texel(0, 0, c, ch) + (texel(nx, 0, c, ch) - texel(0, 0, c, ch)) * fx;
      const double hi = texel(0, ny, c, ch) + (texel(nx, ny, c, ch) - texel(0, ny, c, ch)) * fx;
      return lo + (hi - lo) * fy;
    };
    const double a = plane(0);
    out[ch] = (nz ? a + (plane(nz) - a) * fz : a) / 255.0;
  }
  return RGB(static_cast<float>(out[0]), static_cast<float>(out[1]), static_cast<float>(out[2]));
}

RGB TachyonImage::At(double u, double v, double w, double blur) const {
  if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1 && w >= 0 && w <= 1)) return RGB(0);
  const int n = static_cast<int>(levels_.size());
  const double d = std::clamp(blur, 0.0, 1.0);
  const double m = d * (n - 0.9999);
  const int k = static_cast<int>(m);
  const double frac = m - k;
  if (k < n - 2) {
    const RGB a = Bilinear(levels_[k], u, v, w), b = Bilinear(levels_[k + 1], u, v, w);
    const auto f = static_cast<float>(frac);
    return a + (b - a) * f;
  }
  return Bilinear(levels_.back(), u, v, w);
}

TachyonTextures::TachyonTextures(const Scene& scene) {
  for (const Texture& t : scene.textures) images_.emplace_back(t);
}

RGB TachyonTextures::ColorAt(const Material& material, const Vec3f& point, double path,
                             RGB base) const {
  const ProceduralTexture& t = material.procedural;
  const double px = point.x, py = point.y, pz = point.z;
  const double cx = t.center.x, cy = t.center.y, cz = t.center.z;
  switch (t.function) {
    case TextureFunction::kConstant:
      return base;
    case TextureFunction::kChecker: {
      auto q = [](double p, double c) { return static_cast<long>(std::abs(p - c) * 3 + 0.5) % 2; };
      return (q(px, cx) + q(py, cy) + q(pz, cz)) % 2 ? kCheckerOdd : kCheckerEven;
    }
    case TextureFunction::kGrit: {
      // Tachyon draws from the C library's rand(), shared by its threads: not to be
      // reproduced. The same grain from the point instead.
      const auto bits = [](float f) {
        uint32_t u;
        std::memcpy(&u, &f, 4);
        return static_cast<uint64_t>(u);
      };
      const uint64_t h = Mix64(bits(point.x) ^ Mix64(bits(point.y) ^ Mix64(bits(point.z))));
      return base * static_cast<float>((h % 4096) / 4096.0 * 0.2 + 0.8);
    }
    case TextureFunction::kMarble: {
      double d = px + 0.0006 * TachyonNoise(px, py, pz);
      d = d * (static_cast<int>(d) % 25);
      const double i =
          std::clamp(0.1 * std::abs(d - 10.0 - 20.0 * (static_cast<int>(d) * 0.05)), 0.0, 1.0);
      return RGB(static_cast<float>((1 + std::sin(6.28 * i)) / 2),
                 static_cast<float>((1 + std::sin(16.28 * i)) / 2),
                 static_cast<float>((1 + std::cos(30.28 * i)) / 2));
    }
    case TextureFunction::kWood: {
      const double x = (px - cx) / t.scale.x, y = (py - cy) / t.scale.y, z = (pz - cz) / t.scale.z;
      double r = std::sqrt(x * x + z * z);
      const double angle = z == 0 ? kTachyonPi / 2 : std::atan(x / z);
      r += 3 * std::sin(20 * angle + y / 150);
      const int grain = static_cast<int>(r + 0.5) % 60;
      return grain < 40 ? RGB(0.8f, 1.0f, 0.2f) : RGB(0);
    }
    case TextureFunction::kGradient: {
      const double f =
          std::clamp(static_cast<double>(TachyonNoise(px - cx, py - cy, pz - cz)), 0.01, 1.0);
      return base * static_cast<float>(f);
    }
    case TextureFunction::kCylinderChecker: {
      const double qx = px - cx, qy = py - cy, qz = pz - cz;
      double u = std::acos(qx / std::sqrt(qx * qx + qy * qy)) / kTwoPi;
      if (qy < 0) u = 1 - u;
      const long a = static_cast<long>(std::abs(u) * 18) % 2,
                 b = static_cast<long>(std::abs(qz) * 10) % 2;
      return (a + b) % 2 ? kCheckerOdd : kCheckerEven;
    }
    case TextureFunction::kCylinderImage:
    case TextureFunction::kSphereImage:
    case TextureFunction::kPlaneImage:
    case TextureFunction::kVolumeImage:
      break;
  }
  if (t.image < 0 || t.image >= static_cast<int32_t>(images_.size())) return base;
  const TachyonImage& image = images_[static_cast<size_t>(t.image)];
  const double m = std::abs(t.scale.x) > std::abs(t.scale.y) ? t.scale.x : t.scale.y;
  double u = 0, v = 0, w = 0, blur = 0.05 * path * std::abs(m);
  const double qx = px - cx, qy = py - cy, qz = pz - cz;
  switch (t.function) {
    case TextureFunction::kCylinderImage: {
      // About the world's y axis.
      const double ax = qx, ay = qz, az = qy;
      u = std::acos(ax / std::sqrt(ax * ax + ay * ay)) / kTwoPi;
      if (ay < 0) u = 1 - u;
      v = az;
      blur /= 1e-9 + 8 * std::sqrt(ax * ax + ay * ay + az * az);
      break;
    }
    case TextureFunction::kSphereImage: {
      const double r = std::sqrt(qx * qx + qy * qy + qz * qz);
      const double phi = std::acos(-qy / r);
      v = phi / kTachyonPi;
      const double theta = std::acos((qx / r) / std::sin(phi)) / kTwoPi;
      u = qz > 0 ? theta : 1 - theta;
      blur /= 1e-9 + 8 * r;
      break;
    }
    case TextureFunction::kPlaneImage:
      u = t.uaxis.x * qx + t.uaxis.y * qy + t.uaxis.z * qz;
      v = t.vaxis.x * qx + t.vaxis.y * qy + t.vaxis.z * qz;
      break;
    case TextureFunction::kVolumeImage:
      u = t.uaxis.x * qx + t.uaxis.y * qy + t.uaxis.z * qz;
      v = t.vaxis.x * qx + t.vaxis.y * qy + t.vaxis.z * qz;
      w = Wrap((t.waxis.x * qx + t.waxis.y * qy + t.waxis.z * qz) * t.scale.z + t.rotate.z);
      break;
    default:
      break;
  }
  u = Wrap(u * t.scale.x + t.rotate.x);
  v = Wrap(v * t.scale.y + t.rotate.y);
  return image.At(u, v, w, blur);
}

}  // namespace rowtrace
