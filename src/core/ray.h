// What the intersectors take and give: rays and their closest hits.
#pragma once

#include <cmath>
#include <cstdint>

#include "core/vec.h"

namespace rowtrace {

struct Ray {
  Vec3f org;
  Vec3f dir;  // need not be unit length; t is measured in units of |dir|
  float tnear = 0;
  float tfar = INFINITY;
};

// An index into a scene's materials.
using MaterialId = uint32_t;

constexpr uint32_t kNoObject = 0xffffffffu;

// The triangle a ray leaves, which it cannot meet again: a plane is crossed once, so a hit
// on it could only be the rounding of the ray's own start. Spheres and cones, which the rays
// leaving them may meet again (a refracted ray inside a ball), are never named here.
struct LeftTriangle {
  uint32_t object = kNoObject;
  uint32_t primitive = 0;
};

// `object` is the identity the interpolation's similarity test compares; Scene's object
// numbering says which object a number is.
struct Hit {
  float t = INFINITY;
  uint32_t object = kNoObject;
  uint32_t primitive = 0;  // triangle index inside a mesh; 0 otherwise
  MaterialId material = 0;
  float u = 0, v = 0;      // barycentrics of a triangle hit
  Vec3f geometric_normal;  // unnormalised, as the intersector reports it
  bool valid() const { return object != kNoObject; }
};

}  // namespace rowtrace
