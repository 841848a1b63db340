// What a render is asked for: the size, the samples and the ray tree's reach. Every pixel is
// a pure function of these, the scene and its coordinates.
#pragma once

#include <cstdint>

#include "scene/scene.h"

namespace rowtrace {

struct RenderSettings {
  int width = 600;
  int height = 600;
  int samples_per_pixel = 1;  // a perfect square: n x n stratified, jittered samples
  int max_depth = 5;          // the primary ray is depth 1
  // A reflected or refracted ray whose weight, the largest channel of the product of the
  // reflection and transmission factors along its path, is below this is not cast
  // (POV-Ray's adc_bailout). 0 follows every ray to max_depth.
  float min_weight = 0;
  uint64_t seed = 0;
  // Adaptive sampling, on when adaptive_max > 0 (samples_per_pixel is then unused): a pixel
  // takes adaptive_min samples, then doubles them in rounds until the estimated error of its
  // mean is at most adaptive_threshold or it holds adaptive_max. The samples are cells of the
  // adaptive_max grid, taken in an order that spreads every prefix over the pixel.
  int adaptive_max = 0;  // a perfect square
  int adaptive_min = 2;
  float adaptive_threshold = 1.0f;  // standard error of the mean, 8-bit display units
  // Ambient occlusion (--ao, --ao-distance): rays a shaded point sends, and how far they
  // look; -1 and 0 keep the scene's own.
  int occlusion_samples = -1;
  float occlusion_distance = 0;
  // Path signatures also tell a checker's cells apart (always so under adaptive sampling),
  // for a caller that compares signatures and not colours.
  bool checker_cells_in_signatures = false;
};

// The scene's ambient occlusion with the settings' overrides.
inline AmbientOcclusion OcclusionOf(const Scene& scene, const RenderSettings& settings) {
  AmbientOcclusion o = scene.shading == ShadingModel::kTachyon
                           ? AmbientOcclusion{scene.look.ao_samples, 1e30f, scene.look.ao_color,
                                              scene.look.light_scale}
                           : scene.occlusion;
  if (settings.occlusion_samples >= 0) o.samples = settings.occlusion_samples;
  if (settings.occlusion_distance > 0) o.distance = settings.occlusion_distance;
  return o;
}

}  // namespace rowtrace
