// Exact shape tests shared by the Embree callbacks and the flat intersector.
#pragma once

#include "accel/accel.h"
#include "core/vec.h"
#include "scene/scene.h"

namespace rowtrace {

// Below this transmittance a shadow is total.
constexpr float kOpaqueEnough = 1e-4f;

// Nearest t in (tnear, tfar) where the ray meets the cone's side between its two ends, in
// double precision (cones are few; thin ones are where float would fail). Writes the
// outward normal, flipped inward for an inside-only cone, which rejects hits from outside.
bool IntersectCone(const Cone& c, const Vec3f& org, const Vec3f& dir, float tnear, float tfar,
                   float* t_out, Vec3f* n_out);

// Nearest t in (tnear, tfar) where the ray crosses the disc's plane between its radii (in
// double); the disc's normal as it is.
bool IntersectDisc(const Disc& d, const Vec3f& org, const Vec3f& dir, float tnear, float tfar,
                   float* t_out, Vec3f* n_out);

// Nearest t in (tnear, tfar) where the ray crosses the box's surface, entering or leaving
// (so the inside is seen from within); the face's outward normal.
bool IntersectBox(const Box& b, const Vec3f& org, const Vec3f& dir, float tnear, float tfar,
                  float* t_out, Vec3f* n_out);

// A float sphere test loses the radius against the distance when the ray starts far away
// (|org - centre|^2 swamps r^2). The hit it reports is near the true root; one double
// precision solve puts the point back on the surface.
void RefineSphereHit(const Sphere& s, const Ray& ray, Hit* hit);

}  // namespace rowtrace
