#include "accel/shapes.h"

#include <algorithm>
#include <cmath>

namespace rowtrace {

bool IntersectCone(const Cone& c, const Vec3f& org, const Vec3f& dir, float tnear, float tfar,
                   float* t_out, Vec3f* n_out) {
  const double ax = c.apex.x - c.base.x, ay = c.apex.y - c.base.y, az = c.apex.z - c.base.z;
  const double h = std::sqrt(ax * ax + ay * ay + az * az);
  const double wx = ax / h, wy = ay / h, wz = az / h;
  const double k = (static_cast<double>(c.apex_radius) - c.base_radius) / h;
  const double ox = org.x - c.base.x, oy = org.y - c.base.y, oz = org.z - c.base.z;
  const double s0 = ox * wx + oy * wy + oz * wz;
  const double sd = dir.x * wx + dir.y * wy + dir.z * wz;
  const double p0x = ox - s0 * wx, p0y = oy - s0 * wy, p0z = oz - s0 * wz;
  const double pdx = dir.x - sd * wx, pdy = dir.y - sd * wy, pdz = dir.z - sd * wz;
  const double r0 = c.base_radius + k * s0;
  const double a = pdx * pdx + pdy * pdy + pdz * pdz - k * k * sd * sd;
  const double b = p0x * pdx + p0y * pdy + p0z * pdz - r0 * k * sd;
  const double cc = p0x * p0x + p0y * p0y + p0z * p0z - r0 * r0;
  double roots[2];
  int nroots = 0;
  if (std::abs(a) < 1e-300) {
    if (std::abs(b) < 1e-300) return false;
    roots[nroots++] = -cc / (2 * b);
  } else {
    const double disc = b * b - a * cc;
    if (disc < 0) return false;
    const double sq = std::sqrt(disc);
    // Numerically stable pair of roots.
    const double q = b > 0 ? -(b + sq) : -(b - sq);
    double t1 = q / a, t2 = q != 0 ? cc / q : t1;
    if (t1 > t2) std::swap(t1, t2);
    roots[nroots++] = t1;
    roots[nroots++] = t2;
  }
  for (int i = 0; i < nroots; ++i) {
    const double t = roots[i];
    if (!(t > tnear && t < tfar)) continue;
    const double s = s0 + t * sd;
    if (s < 0 || s > h) continue;
    const double px = p0x + t * pdx, py = p0y + t * pdy, pz = p0z + t * pdz;
    const double radius = c.base_radius + k * s;
    double nx = px - radius * k * wx, ny = py - radius * k * wy, nz = pz - radius * k * wz;
    // A cone nearly flat (a wide disc of tiny height) has a slope k past a float's range:
    // its normal is brought into range, keeping its direction. Others keep their floats.
    const double largest = std::max({std::abs(nx), std::abs(ny), std::abs(nz)});
    if (largest > 1e30) nx /= largest, ny /= largest, nz /= largest;
    Vec3f n(static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(nz));
    if (c.inside_only) {
      if (Dot(n, dir) < 0) continue;
      n = -n;
    }
    *t_out = static_cast<float>(t);
    *n_out = n;
    return true;
  }
  return false;
}

bool IntersectDisc(const Disc& d, const Vec3f& org, const Vec3f& dir, float tnear, float tfar,
                   float* t_out, Vec3f* n_out) {
  const double nx = d.normal.x, ny = d.normal.y, nz = d.normal.z;
  const double dn = dir.x * nx + dir.y * ny + dir.z * nz;
  if (dn == 0) return false;
  const double ox = d.center.x - org.x, oy = d.center.y - org.y, oz = d.center.z - org.z;
  const double t = (ox * nx + oy * ny + oz * nz) / dn;
  if (!(t > tnear && t < tfar)) return false;
  const double px = dir.x * t - ox, py = dir.y * t - oy, pz = dir.z * t - oz;
  const double r2 = px * px + py * py + pz * pz;
  const double inner = d.inner, outer = d.outer;
  if (!(r2 > inner * inner && r2 < outer * outer)) return false;
  *t_out = static_cast<float>(t);
  *n_out = d.normal;
  return true;
}

bool IntersectBox(const Box& b, const Vec3f& org, const Vec3f& dir, float tnear, float tfar,
                  float* t_out, Vec3f* n_out) {
  const double o[3] = {org.x, org.y, org.z}, v[3] = {dir.x, dir.y, dir.z};
  const double lo[3] = {b.min.x, b.min.y, b.min.z}, hi[3] = {b.max.x, b.max.y, b.max.z};
  double t0 = -INFINITY, t1 = INFINITY;
  int axis0 = -1, axis1 = -1;
  for (int a = 0; a < 3; ++a) {
    if (v[a] == 0) {
      if (o[a] < lo[a] || o[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - o[a]) / v[a], tb = (hi[a] - o[a]) / v[a];
    if (ta > tb) std::swap(ta, tb);
    if (ta > t0) t0 = ta, axis0 = a;
    if (tb < t1) t1 = tb, axis1 = a;
  }
  if (t0 > t1) return false;
  double t;
  int axis;
  if (t0 > tnear && t0 < tfar) {
    t = t0, axis = axis0;
  } else if (t1 > tnear && t1 < tfar) {
    t = t1, axis = axis1;
  } else {
    return false;
  }
  if (axis < 0) return false;
  // Outward: the face of the side the point lies on.
  const double p = o[axis] + v[axis] * t;
  float n[3] = {0, 0, 0};
  n[axis] = std::abs(p - hi[axis]) < std::abs(p - lo[axis]) ? 1.0f : -1.0f;
  *t_out = static_cast<float>(t);
  *n_out = Vec3f(n[0], n[1], n[2]);
  return true;
}

void RefineSphereHit(const Sphere& s, const Ray& ray, Hit* hit) {
  const Vec3f rel = ray.org - s.center;
  // Within a hundred radii, float keeps r^2 to better than 1e-3 of itself: enough.
  if (Dot(rel, rel) < 1e4f * s.radius * s.radius) return;
  const double ox = ray.org.x - s.center.x, oy = ray.org.y - s.center.y,
               oz = ray.org.z - s.center.z;
  const double dx = ray.dir.x, dy = ray.dir.y, dz = ray.dir.z;
  const double a = dx * dx + dy * dy + dz * dz;
  const double b = ox * dx + oy * dy + oz * dz;
  // Distance from the centre to the ray's line, squared, computed without cancellation.
  const double px = ox - b / a * dx, py = oy - b / a * dy, pz = oz - b / a * dz;
  const double r = s.radius;
  const double h = r * r - (px * px + py * py + pz * pz);
  if (h < 0) return;  // grazing: keep the float answer
  const double half = std::sqrt(h * a) / a;
  const double t_mid = -b / a;
  const double t1 = t_mid - half, t2 = t_mid + half;
  const double t = std::abs(t1 - hit->t) <= std::abs(t2 - hit->t) ? t1 : t2;
  if (t > ray.tnear && t < ray.tfar) hit->t = static_cast<float>(t);
}

}  // namespace rowtrace
