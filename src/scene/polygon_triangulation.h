// Triangulation of one OBJ face: a simple polygon in 3D, convex or not.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace rowtrace {

// Whether triangle (a, b, c) has no area to render: its corners lie on a line (to a
// relative 1e-7 of its edges), coincide, or are not finite. Every loader leaves such a
// triangle out and says so.
inline bool ZeroArea(const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  const Vec3f e1 = b - a, e2 = c - a;
  const float area2 = Length(Cross(e1, e2));
  return !(area2 > 1e-7f * Length(e1) * Length(e2)) || !std::isfinite(area2);
}

// Appends the polygon's triangles to `out` as corner numbers (0 to n-1), three per
// triangle, wound as the polygon is. A convex polygon is fanned from corner 0 (what OBJ
// writers mean by a convex face); any other is ear-clipped in the plane the polygon faces
// most, so that a concave one keeps its shape. A polygon that is not simple (it crosses
// itself, or is degenerate) still gets n - 2 triangles, if not a meaningful set.
void TriangulatePolygon(const Vec3f* points, size_t n, std::vector<uint32_t>* out);

}  // namespace rowtrace
