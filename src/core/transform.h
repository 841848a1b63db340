// Affine transforms of 3D space: a 4x4 matrix whose last row is 0 0 0 1, applied to
// points, directions and surface normals.
#pragma once

#include <array>
#include <optional>

#include "core/vec.h"

namespace rowtrace {

struct Transform {
  // Row-major; a point p maps to m * (p, 1). Doubles, so that composing many transforms
  // does not drift before the final conversion to float.
  double m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};

  static Transform Identity() { return {}; }
  // 16 numbers in row-major order. Not checked: see IsAffine and IsFinite.
  static Transform FromRowMajor(const std::array<double, 16>& v);
  static Transform Translate(const Vec3f& d);
  static Transform Scale(float s);
  static Transform Scale(const Vec3f& s);
  // Counter-clockwise by `degrees` about `axis` (need not be unit length, must not be zero),
  // looking from the axis' tip towards the origin (right-handed).
  static Transform Rotate(const Vec3f& axis, float degrees);

  // (a * b) applies b first, then a.
  Transform operator*(const Transform& o) const;

  Vec3f Point(const Vec3f& p) const;      // with translation
  Vec3f Direction(const Vec3f& d) const;  // without translation, not normalised
  // The inverse transpose of the linear part, normalised; needs an invertible transform.
  Vec3f Normal(const Vec3f& n) const;

  bool IsAffine() const;  // last row exactly 0 0 0 1
  bool IsFinite() const;
  bool IsIdentity() const;
  double Determinant() const;  // of the 3x3 linear part
  // Inverse of an affine transform; nullopt when the linear part is singular.
  std::optional<Transform> Inverse() const;
  // The factor s when the linear part is s times a rotation (or a reflection), within a
  // relative `tolerance`; nullopt for a shear, a non-uniform scale or a singular matrix.
  std::optional<double> UniformScale(double tolerance = 1e-5) const;
};

}  // namespace rowtrace
