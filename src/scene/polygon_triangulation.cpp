#include "scene/polygon_triangulation.h"

#include <algorithm>
#include <cmath>

namespace rowtrace {

namespace {

struct P2 {
  double x, y;
};

double Cross2(const P2& a, const P2& b, const P2& c) {
  return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// The polygon projected along the axis of its Newell normal's largest component, turned
// so that it winds counter-clockwise, into `q` (reused: meshes have millions of faces).
void Project(const Vec3f* p, size_t n, std::vector<P2>& q) {
  double nx = 0, ny = 0, nz = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& a = p[i];
    const Vec3f& b = p[(i + 1) % n];
    nx += (static_cast<double>(a.y) - b.y) * (static_cast<double>(a.z) + b.z);
    ny += (static_cast<double>(a.z) - b.z) * (static_cast<double>(a.x) + b.x);
    nz += (static_cast<double>(a.x) - b.x) * (static_cast<double>(a.y) + b.y);
  }
  const double ax = std::abs(nx), ay = std::abs(ny), az = std::abs(nz);
  q.resize(n);
  for (size_t i = 0; i < n; ++i) {
    if (az >= ax && az >= ay)
      q[i] = {p[i].x, nz >= 0 ? p[i].y : -static_cast<double>(p[i].y)};
    else if (ax >= ay)
      q[i] = {p[i].y, nx >= 0 ? p[i].z : -static_cast<double>(p[i].z)};
    else
      q[i] = {p[i].z, ny >= 0 ? p[i].x : -static_cast<double>(p[i].x)};
  }
}

bool Convex(const std::vector<P2>& q) {
  const size_t n = q.size();
  for (size_t i = 0; i < n; ++i)
    if (Cross2(q[i], q[(i + 1) % n], q[(i + 2) % n]) < 0) return false;
  return true;
}

bool InsideTriangle(const P2& a, const P2& b, const P2& c, const P2& p) {
  return Cross2(a, b, p) >= 0 && Cross2(b, c, p) >= 0 && Cross2(c, a, p) >= 0;
}

// How far apart two corners may be and still count as one: the points of a keyhole's slit
// are often written twice, computed apart, a rounding error away from each other.
double SameDistance(const std::vector<P2>& q) {
  double lo_x = q[0].x, hi_x = q[0].x, lo_y = q[0].y, hi_y = q[0].y;
  for (const P2& p : q) {
    lo_x = std::min(lo_x, p.x);
    hi_x = std::max(hi_x, p.x);
    lo_y = std::min(lo_y, p.y);
    hi_y = std::max(hi_y, p.y);
  }
  return 1e-6 * std::max(hi_x - lo_x, hi_y - lo_y);
}

// Whether the corner ring[i] with its neighbours is an ear: convex, and no other remaining
// corner inside it (corners at the same place as one of its three do not count).
bool IsEar(const std::vector<P2>& q, const std::vector<uint32_t>& ring, size_t i, double same_d) {
  const size_t m = ring.size();
  const P2& a = q[ring[(i + m - 1) % m]];
  const P2& b = q[ring[i]];
  const P2& c = q[ring[(i + 1) % m]];
  if (Cross2(a, b, c) <= same_d * same_d) return false;
  auto same = [&](const P2& u, const P2& v) {
    return std::abs(u.x - v.x) <= same_d && std::abs(u.y - v.y) <= same_d;
  };
  for (size_t j = 0; j < m; ++j) {
    if (j == i || j == (i + m - 1) % m || j == (i + 1) % m) continue;
    const P2& p = q[ring[j]];
    if (same(p, a) || same(p, b) || same(p, c)) continue;
    if (InsideTriangle(a, b, c, p)) return false;
  }
  return true;
}

}  // namespace

void TriangulatePolygon(const Vec3f* points, size_t n, std::vector<uint32_t>* out) {
  if (n < 3) return;
  if (n == 3) {
    out->insert(out->end(), {0, 1, 2});
    return;
  }
  thread_local std::vector<P2> q;
  Project(points, n, q);
  if (Convex(q)) {
    for (uint32_t k = 1; k + 1 < n; ++k) out->insert(out->end(), {0, k, k + 1});
    return;
  }
  const double same_d = SameDistance(q);
  std::vector<uint32_t> ring(n);
  for (uint32_t i = 0; i < n; ++i) ring[i] = i;
  size_t at = 0;
  while (ring.size() > 3) {
    const size_t m = ring.size();
    size_t ear = m;
    for (size_t tried = 0; tried < m && ear == m; ++tried)
      if (IsEar(q, ring, (at + tried) % m, same_d)) ear = (at + tried) % m;
    if (ear == m) ear = at % m;  // no ear: not a simple polygon; clip anyway
    out->insert(out->end(), {ring[(ear + m - 1) % m], ring[ear], ring[(ear + 1) % m]});
    ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(ear));
    at = ear % ring.size();
  }
  out->insert(out->end(), {ring[0], ring[1], ring[2]});
}

}  // namespace rowtrace
