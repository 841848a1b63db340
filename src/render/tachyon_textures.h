// Tachyon's textures (TEXFUNC 1-10) as Tachyon evaluates them: its noise table and its
// procedural colours, and its image maps, MIP-mapped and looked up by the distance the ray
// has travelled. Private to render/: the Tachyon integrator's.
#pragma once

#include <cstdint>
#include <vector>

#include "core/color.h"
#include "scene/scene.h"

namespace rowtrace {

// One image of Scene::textures as Tachyon samples it: 8-bit texels taken as they are (no
// colour curve), a pyramid of halved levels, bilinear within a level, texel centres on the
// integer lattice and no wrap across the edges.
class TachyonImage {
 public:
  explicit TachyonImage(const Texture& texture);
  // The colour at (u, v[, w]) in [0, 1], `blur` in [0, 1] choosing the level (0 the image
  // itself); black outside the unit square, as in Tachyon.
  RGB At(double u, double v, double w, double blur) const;

 private:
  struct Level {
    int width, height, depth;
    std::vector<uint8_t> rgb;
  };
  RGB Bilinear(const Level& l, double u, double v, double w) const;
  std::vector<Level> levels_;
};

class TachyonTextures {
 public:
  explicit TachyonTextures(const Scene& scene);
  // The colour of `material` at hit point `p`, a ray having travelled `path` to it; `base`
  // is the colour the texture function starts from (its COLOR, or vertex colours).
  RGB ColorAt(const Material& material, const Vec3f& p, double path, RGB base) const;

 private:
  std::vector<TachyonImage> images_;
};

// Tachyon's value noise: an integer from 0 to 12000, periodic over 28 units.
int TachyonNoise(double x, double y, double z);

}  // namespace rowtrace
