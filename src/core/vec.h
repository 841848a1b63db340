// Small value types for 3D geometry: points, directions and normals share Vec3f.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace rowtrace {

struct Vec3f {
  float x = 0, y = 0, z = 0;

  constexpr Vec3f() = default;
  constexpr Vec3f(float x_, float y_, float z_) : x(x_), y(y_), z(z_) {}

  constexpr float operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  constexpr Vec3f operator-() const { return {-x, -y, -z}; }
  constexpr Vec3f& operator+=(const Vec3f& o) {
    x += o.x;
    y += o.y;
    z += o.z;
    return *this;
  }
  constexpr Vec3f& operator-=(const Vec3f& o) {
    x -= o.x;
    y -= o.y;
    z -= o.z;
    return *this;
  }
  constexpr Vec3f& operator*=(float s) {
    x *= s;
    y *= s;
    z *= s;
    return *this;
  }
  constexpr bool operator==(const Vec3f&) const = default;
};

constexpr Vec3f operator+(Vec3f a, const Vec3f& b) { return a += b; }
constexpr Vec3f operator-(Vec3f a, const Vec3f& b) { return a -= b; }
constexpr Vec3f operator*(Vec3f a, float s) { return a *= s; }
constexpr Vec3f operator*(float s, Vec3f a) { return a *= s; }
constexpr Vec3f operator/(const Vec3f& a, float s) { return {a.x / s, a.y / s, a.z / s}; }

constexpr float Dot(const Vec3f& a, const Vec3f& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
constexpr Vec3f Cross(const Vec3f& a, const Vec3f& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
// A float cannot hold the square of a length beyond about 1.8e19, nor keep its bits below
// about 1e-19: such vectors are measured in double. Elsewhere these are plain float, bit for
// bit, so scenes of ordinary size are untouched.
inline bool SquareFitsFloat(float squared) {
  return squared >= std::numeric_limits<float>::min() &&
         squared <= std::numeric_limits<float>::max();
}
inline double WideLength(const Vec3f& v) {
  const double x = v.x, y = v.y, z = v.z;
  return std::sqrt(x * x + y * y + z * z);
}
inline float Length(const Vec3f& v) {
  const float squared = Dot(v, v);
  return SquareFitsFloat(squared) ? std::sqrt(squared) : static_cast<float>(WideLength(v));
}
inline Vec3f Normalize(const Vec3f& v) {
  const float squared = Dot(v, v);
  if (SquareFitsFloat(squared)) return v / std::sqrt(squared);
  const double length = WideLength(v);
  return {static_cast<float>(v.x / length), static_cast<float>(v.y / length),
          static_cast<float>(v.z / length)};
}
inline Vec3f Min(const Vec3f& a, const Vec3f& b) {
  return {std::min(a.x, b.x), std::min(a.y, b.y), std::min(a.z, b.z)};
}
inline Vec3f Max(const Vec3f& a, const Vec3f& b) {
  return {std::max(a.x, b.x), std::max(a.y, b.y), std::max(a.z, b.z)};
}
inline bool IsFinite(const Vec3f& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

// Mirror direction d about the normal n (both unit length).
inline Vec3f Reflect(const Vec3f& d, const Vec3f& n) { return d - n * (2.0f * Dot(d, n)); }

// Refracts unit direction d through a surface with unit normal n facing against d,
// with eta = n_from / n_to. Returns false on total internal reflection.
inline bool Refract(const Vec3f& d, const Vec3f& n, float eta, Vec3f* out) {
  const float cos_i = -Dot(d, n);
  const float sin2_t = eta * eta * (1.0f - cos_i * cos_i);
  if (sin2_t > 1.0f) return false;
  const float cos_t = std::sqrt(1.0f - sin2_t);
  *out = d * eta + n * (eta * cos_i - cos_t);
  return true;
}

// Unpolarised Fresnel reflectance of a dielectric interface; cos_i > 0 on the incident side.
inline float FresnelDielectric(float cos_i, float eta_i, float eta_t) {
  cos_i = std::clamp(cos_i, 0.0f, 1.0f);
  const float sin_t = eta_i / eta_t * std::sqrt(std::max(0.0f, 1.0f - cos_i * cos_i));
  if (sin_t >= 1.0f) return 1.0f;
  const float cos_t = std::sqrt(std::max(0.0f, 1.0f - sin_t * sin_t));
  const float r_par = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
  const float r_perp = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
  return 0.5f * (r_par * r_par + r_perp * r_perp);
}

// `p` moved along `normal` onto the plane through `on` (both in double: the move is the
// point's distance from the plane, which float would get no better than the point itself).
inline Vec3f OntoPlane(const Vec3f& p, const Vec3f& on, const Vec3f& normal) {
  const double nx = normal.x, ny = normal.y, nz = normal.z;
  const double nn = nx * nx + ny * ny + nz * nz;
  if (!(nn > 0)) return p;
  const double d =
      ((static_cast<double>(p.x) - on.x) * nx + (static_cast<double>(p.y) - on.y) * ny +
       (static_cast<double>(p.z) - on.z) * nz) /
      nn;
  return Vec3f(static_cast<float>(p.x - d * nx), static_cast<float>(p.y - d * ny),
               static_cast<float>(p.z - d * nz));
}

struct Bounds3f {
  Vec3f lo{INFINITY, INFINITY, INFINITY};
  Vec3f hi{-INFINITY, -INFINITY, -INFINITY};

  void Extend(const Vec3f& p) {
    lo = Min(lo, p);
    hi = Max(hi, p);
  }
  void Extend(const Bounds3f& b) {
    lo = Min(lo, b.lo);
    hi = Max(hi, b.hi);
  }
  bool Empty() const { return lo.x > hi.x || lo.y > hi.y || lo.z > hi.z; }
  Vec3f Center() const { return (lo + hi) * 0.5f; }
  Vec3f Diagonal() const { return hi - lo; }
};

constexpr float kPi = 3.14159265358979323846f;
constexpr double kPiDouble = 3.14159265358979323846;
constexpr float Radians(float degrees) { return degrees * kPi / 180.0f; }
constexpr double Radians(double degrees) { return degrees * kPiDouble / 180.0; }
constexpr float Degrees(float radians) { return radians * 180.0f / kPi; }

}  // namespace rowtrace
