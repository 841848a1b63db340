// The weights of a hit's reflected and refracted rays: Material::SpecularAt, and the
// renderer's per-ISA shading, which takes its own copy (an unnamed namespace, on purpose)
// so that it is built for the renderer's ISA and never shared with baseline code.
#pragma once

#include <algorithm>

#include "scene/scene.h"

namespace rowtrace {
namespace {

inline Material::SpecularWeights SpecularWeightsOf(const Material& m, const Vec3f& dir,
                                                   const Vec3f& n, bool entering) {
  Material::SpecularWeights w{m.reflection, m.transmission, Vec3f()};
  if (!m.Transmissive()) return w;
  const float eta_i = entering ? 1.0f : m.ior;
  const float eta_t = entering ? m.ior : 1.0f;
  const bool has_refraction = Refract(dir, n, eta_i / eta_t, &w.refracted_dir);
  if (m.fresnel) {
    const float f = has_refraction ? FresnelDielectric(-Dot(dir, n), eta_i, eta_t) : 1.0f;
    w.reflect = RGB(std::max(w.reflect.r, f), std::max(w.reflect.g, f), std::max(w.reflect.b, f));
    w.transmit = w.transmit * (RGB(1) - w.reflect);
  } else if (!has_refraction) {
    w.reflect += w.transmit;  // what would have been transmitted is reflected
  }
  if (!has_refraction) w.transmit = RGB(0);
  return w;
}

}  // namespace
}  // namespace rowtrace
