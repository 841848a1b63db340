#include "render/ray_tree_estimate.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace rowtrace {

RayTreeEstimate EstimateRayTree(const Scene& scene, const Accel& accel,
                                const RenderSettings& settings, bool precise) {
  RayTreeEstimate e;
  const int top = std::min(settings.max_depth, kProbeDepth);
  e.probe_depth = top;
  constexpr int kGrid = 8;
  double rays[3] = {};  // at depths top - 2, top - 1 and top, per sample
  for (int k = 0; k < 3; ++k) {
    const int depth = top - 2 + k;
    if (depth < 1) continue;
    RenderSettings probe = settings;
    probe.samples_per_pixel = 1;
    probe.adaptive_max = 0;
    probe.max_depth = depth;
    const Renderer renderer(scene, accel, probe);
    auto trace_grid = [&](RayStats* stats) {
      for (int j = 0; j < kGrid; ++j)
        for (int i = 0; i < kGrid; ++i)
          renderer.TracePixel((2 * i + 1) * settings.width / (2 * kGrid),
                              (2 * j + 1) * settings.height / (2 * kGrid), stats);
    };
    RayStats stats;
    const auto cold = std::chrono::steady_clock::now();
    trace_grid(&stats);
    rays[k] = static_cast<double>(stats.Total()) / (kGrid * kGrid);
    if (k < 2) continue;
    e.seconds_per_ray =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - cold).count() /
        std::max<double>(1, static_cast<double>(stats.Total()));
    if (!precise) continue;
    // The deepest probe, again, timed: the first pass paid for cold caches. The fastest of
    // a few passes, each a few milliseconds at least, stands for the render's pace.
    for (int pass = 0; pass < 5; ++pass) {
      RayStats timed;
      const auto t0 = std::chrono::steady_clock::now();
      int repeats = 0;
      double seconds = 0;
      do {
        trace_grid(&timed);
        ++repeats;
        seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      } while (seconds < 0.005 && repeats < 1000);
      const double per_ray = seconds / std::max<double>(1, static_cast<double>(timed.Total()));
      if (pass == 0 || per_ray < e.seconds_per_ray) e.seconds_per_ray = per_ray;
    }
  }
  e.rays_per_sample = rays[2];
  const double last = rays[2] - rays[1], before = rays[1] - rays[0];
  if (settings.max_depth <= top || last <= 0 || before <= 0) return e;
  e.growth = last / before;
  const int more = settings.max_depth - top;
  const double g = e.growth;
  // last * (g + g^2 + ... + g^more), in closed form where g is not 1.
  e.rays_per_sample +=
      std::abs(g - 1) < 1e-9 ? last * more : last * g * (std::pow(g, more) - 1) / (g - 1);
  return e;
}

}  // namespace rowtrace
