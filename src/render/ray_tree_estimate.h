// How many rays a sample's tree will hold at the render's depth, from a few probe pixels
// traced at shallower depths: a deep --depth with a small --min-weight can turn a render of
// seconds into one of days, and the user should hear of it before the days start.
#pragma once

#include "accel/accel.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace rowtrace {

struct RayTreeEstimate {
  int probe_depth = 0;         // the deepest level traced; settings.max_depth if shallower
  double growth = 0;           // rays at probe_depth over rays one level up
  double rays_per_sample = 0;  // every ray of a sample's tree, to settings.max_depth
  double seconds_per_ray = 0;  // on one thread, as the probes took them
};

// Probes an 8 x 8 grid of pixels, one sample each, at the three depths up to
// min(settings.max_depth, kProbeDepth), and extends the last level's growth geometrically
// to settings.max_depth (a growth under 1 sums to a bound; over 1 it compounds). The pace
// is the deepest probe's, taken once from cold caches (which only overstates it), or with
// `precise`, the fastest of a few warm passes of some milliseconds each.
RayTreeEstimate EstimateRayTree(const Scene& scene, const Accel& accel,
                                const RenderSettings& settings, bool precise);
constexpr int kProbeDepth = 12;

}  // namespace rowtrace
