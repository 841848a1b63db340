// Triangulation of one OBJ face: a simple polygon in 3D, convex or not.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace rowtrace {

// Appends the polygon's triangles to `out` as corner numbers (0 to n-1), three per
// triangle, wound as the polygon is. A convex polygon is fanned from corner 0 (what OBJ
// writers mean by a convex face); any other is ear-clipped in the plane the polygon faces
// most, so that a concave one keeps its shape. A polygon that is not simple (it crosses
// itself, or is degenerate) still gets n - 2 triangles, if not a meaningful set.
void TriangulatePolygon(const Vec3f* points, size_t n, std::vector<uint32_t>* out);

}  // namespace rowtrace
