#include "core/transform.h"

#include <cmath>

namespace rowtrace {

Transform Transform::FromRowMajor(const std::array<double, 16>& v) {
  Transform t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) t.m[r][c] = v[static_cast<size_t>(4 * r + c)];
  return t;
}

Transform Transform::Translate(const Vec3f& d) {
  Transform t;
  t.m[0][3] = d.x;
  t.m[1][3] = d.y;
  t.m[2][3] = d.z;
  return t;
}

Transform Transform::Scale(float s) { return Scale(Vec3f(s, s, s)); }

Transform Transform::Scale(const Vec3f& s) {
  Transform t;
  t.m[0][0] = s.x;
  t.m[1][1] = s.y;
  t.m[2][2] = s.z;
  return t;
}

Transform Transform::Rotate(const Vec3f& axis, float degrees) {
  const double len =
      std::sqrt(double{axis.x} * axis.x + double{axis.y} * axis.y + double{axis.z} * axis.z);
  const double x = axis.x / len, y = axis.y / len, z = axis.z / len;
  const double a = Radians(static_cast<double>(degrees));
  const double c = std::cos(a), s = std::sin(a), k = 1 - c;
  Transform t;
  t.m[0][0] = c + x * x * k;
  t.m[0][1] = x * y * k - z * s;
  t.m[0][2] = x * z * k + y * s;
  t.m[1][0] = y * x * k + z * s;
  t.m[1][1] = c + y * y * k;
  t.m[1][2] = y * z * k - x * s;
  t.m[2][0] = z * x * k - y * s;
  t.m[2][1] = z * y * k + x * s;
  t.m[2][2] = c + z * z * k;
  return t;
}

Transform Transform::operator*(const Transform& o) const {
  Transform t;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      double sum = 0;
      for (int k = 0; k < 4; ++k) sum += m[r][k] * o.m[k][c];
      t.m[r][c] = sum;
    }
  return t;
}

Vec3f Transform::Point(const Vec3f& p) const {
  return {static_cast<float>(m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3]),
          static_cast<float>(m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3]),
          static_cast<float>(m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3])};
}

Vec3f Transform::Direction(const Vec3f& d) const {
  return {static_cast<float>(m[0][0] * d.x + m[0][1] * d.y + m[0][2] * d.z),
          static_cast<float>(m[1][0] * d.x + m[1][1] * d.y + m[1][2] * d.z),
          static_cast<float>(m[2][0] * d.x + m[2][1] * d.y + m[2][2] * d.z)};
}

Vec3f Transform::Normal(const Vec3f& n) const {
  // The cofactor matrix is det * inverse transpose; the positive factor |det| vanishes in
  // the normalisation, and the sign keeps the normal on the same side for mirrors.
  const auto& a = m;
  const double c00 = a[1][1] * a[2][2] - a[1][2] * a[2][1];
  const double c01 = a[1][2] * a[2][0] - a[1][0] * a[2][2];
  const double c02 = a[1][0] * a[2][1] - a[1][1] * a[2][0];
  const double c10 = a[0][2] * a[2][1] - a[0][1] * a[2][2];
  const double c11 = a[0][0] * a[2][2] - a[0][2] * a[2][0];
  const double c12 = a[0][1] * a[2][0] - a[0][0] * a[2][1];
  const double c20 = a[0][1] * a[1][2] - a[0][2] * a[1][1];
  const double c21 = a[0][2] * a[1][0] - a[0][0] * a[1][2];
  const double c22 = a[0][0] * a[1][1] - a[0][1] * a[1][0];
  const double sign = Determinant() < 0 ? -1.0 : 1.0;
  const double x = sign * (c00 * n.x + c01 * n.y + c02 * n.z);
  const double y = sign * (c10 * n.x + c11 * n.y + c12 * n.z);
  const double z = sign * (c20 * n.x + c21 * n.y + c22 * n.z);
  const double len = std::sqrt(x * x + y * y + z * z);
  if (!(len > 0)) return {0, 0, 0};
  return {static_cast<float>(x / len), static_cast<float>(y / len), static_cast<float>(z / len)};
}

bool Transform::IsAffine() const {
  return m[3][0] == 0 && m[3][1] == 0 && m[3][2] == 0 && m[3][3] == 1;
}

bool Transform::IsFinite() const {
  for (const auto& row : m)
    for (double v : row)
      if (!std::isfinite(v)) return false;
  return true;
}

bool Transform::IsIdentity() const {
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      if (m[r][c] != (r == c ? 1.0 : 0.0)) return false;
  return true;
}

double Transform::Determinant() const {
  const auto& a = m;
  return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
         a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
         a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
}

std::optional<Transform> Transform::Inverse() const {
  const double det = Determinant();
  if (!(std::abs(det) > 0) || !std::isfinite(det)) return std::nullopt;
  const auto& a = m;
  Transform t;
  const double inv = 1.0 / det;
  t.m[0][0] = (a[1][1] * a[2][2] - a[1][2] * a[2][1]) * inv;
  t.m[0][1] = (a[0][2] * a[2][1] - a[0][1] * a[2][2]) * inv;
  t.m[0][2] = (a[0][1] * a[1][2] - a[0][2] * a[1][1]) * inv;
  t.m[1][0] = (a[1][2] * a[2][0] - a[1][0] * a[2][2]) * inv;
  t.m[1][1] = (a[0][0] * a[2][2] - a[0][2] * a[2][0]) * inv;
  t.m[1][2] = (a[0][2] * a[1][0] - a[0][0] * a[1][2]) * inv;
  t.m[2][0] = (a[1][0] * a[2][1] - a[1][1] * a[2][0]) * inv;
  t.m[2][1] = (a[0][1] * a[2][0] - a[0][0] * a[2][1]) * inv;
  t.m[2][2] = (a[0][0] * a[1][1] - a[0][1] * a[1][0]) * inv;
  for (int r = 0; r < 3; ++r)
    t.m[r][3] = -(t.m[r][0] * a[0][3] + t.m[r][1] * a[1][3] + t.m[r][2] * a[2][3]);
  return t;
}

std::optional<double> Transform::UniformScale(double tolerance) const {
  // L^T L = s^2 I exactly when the columns of L are orthogonal and of equal length s.
  double g[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double sum = 0;
      for (int k = 0; k < 3; ++k) sum += m[k][i] * m[k][j];
      g[i][j] = sum;
    }
  const double s2 = (g[0][0] + g[1][1] + g[2][2]) / 3.0;
  if (!(s2 > 0) || !std::isfinite(s2)) return std::nullopt;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::abs(g[i][j] - (i == j ? s2 : 0.0)) > tolerance * s2) return std::nullopt;
  return std::sqrt(s2);
}

}  // namespace rowtrace
