#include "scene/polygon_triangulation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rowtrace {
namespace {

double Area(const std::vector<Vec3f>& p, const std::vector<uint32_t>& tri) {
  double sum = 0;
  for (size_t t = 0; t + 2 < tri.size(); t += 3)
    sum += 0.5 * Length(Cross(p[tri[t + 1]] - p[tri[t]], p[tri[t + 2]] - p[tri[t]]));
  return sum;
}

// Whether point q (z = 0) lies inside one of the triangles.
bool Covered(const std::vector<Vec3f>& p, const std::vector<uint32_t>& tri, Vec3f q) {
  for (size_t t = 0; t + 2 < tri.size(); t += 3) {
    const Vec3f a = p[tri[t]], b = p[tri[t + 1]], c = p[tri[t + 2]];
    const float d1 = Cross(b - a, q - a).z, d2 = Cross(c - b, q - b).z, d3 = Cross(a - c, q - c).z;
    if ((d1 > 0 && d2 > 0 && d3 > 0) || (d1 < 0 && d2 < 0 && d3 < 0)) return true;
  }
  return false;
}

TEST(PolygonTriangulation, ConvexPolygonsAreFannedFromTheFirstCorner) {
  const std::vector<Vec3f> quad = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<uint32_t> tri;
  TriangulatePolygon(quad.data(), quad.size(), &tri);
  EXPECT_EQ(tri, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
}

TEST(PolygonTriangulation, ConcaveLShapeKeepsItsNotch) {
  // An L in the y-z plane, wound clockwise seen from +x: the projection must not matter.
  const std::vector<Vec3f> l = {{0, 0, 0}, {0, 0, 2}, {0, 1, 2}, {0, 1, 1}, {0, 2, 1}, {0, 2, 0}};
  std::vector<uint32_t> tri;
  TriangulatePolygon(l.data(), l.size(), &tri);
  ASSERT_EQ(tri.size(), 12u);
  EXPECT_NEAR(Area(l, tri), 3.0, 1e-6);  // a fan from corner 0 would cover 4 - 1 + 1
}

TEST(PolygonTriangulation, KeyholeRingLeavesItsHoleOpen) {
  // A ring as OBJ exporters write one: the outer circle, a slit in, the inner circle back.
  const int n = 24;
  std::vector<Vec3f> ring;
  for (int i = 0; i <= n; ++i) {
    const double a = 2 * kPi * i / n;
    ring.push_back(Vec3f(2 * std::cos(a), 2 * std::sin(a), 0));
  }
  for (int i = n; i >= 0; --i) {
    const double a = 2 * kPi * i / n;
    ring.push_back(Vec3f(std::cos(a), std::sin(a), 0));
  }
  std::vector<uint32_t> tri;
  TriangulatePolygon(ring.data(), ring.size(), &tri);
  EXPECT_EQ(tri.size(), 3 * (ring.size() - 2));
  EXPECT_FALSE(Covered(ring, tri, Vec3f(0, 0, 0)));
  EXPECT_FALSE(Covered(ring, tri, Vec3f(0.3f, -0.5f, 0)));
  EXPECT_TRUE(Covered(ring, tri, Vec3f(0, 1.5f, 0)));
  EXPECT_TRUE(Covered(ring, tri, Vec3f(-1.5f, 0.1f, 0)));
  const double ring_area = n * 0.5 * std::sin(2 * kPi / n) * (4 - 1);
  EXPECT_NEAR(Area(ring, tri), ring_area, 1e-4);
}

}  // namespace
}  // namespace rowtrace
