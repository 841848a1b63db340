// The camera model: maps a position on the film (in pixels, y down) to a primary ray, and
// a point of the scene back to the film. One class for every projection, chosen by the
// scene's camera; the projection is a switch, not a virtual call, so that the ray of each
// sample is made inline in the sampling loops.
#pragma once

#include "core/ray.h"
#include "scene/scene.h"

namespace rowtrace {

class CameraModel {
 public:
  CameraModel(const Camera& camera, int width, int height);

  // (fx, fy) in pixel units: (0, 0) is the top-left corner of the image, (x + 0.5, y + 0.5)
  // the centre of pixel (x, y). The direction is not normalised.
  Ray GenerateRay(float fx, float fy) const {
    const float sx = (fx - half_width_) * pixel_size_;
    const float sy = (half_height_ - fy) * pixel_size_;
    return Ray{eye_, forward_ + right_ * sx + up_ * sy, 0.0f, INFINITY};
  }

  // Where point `p` appears on the film, as GenerateRay's (fx, fy); false when `p` does not
  // lie in front of the eye.
  bool Project(const Vec3f& p, float* fx, float* fy) const {
    const Vec3f v = p - eye_;
    const float depth = Dot(v, forward_);
    if (!(depth > 0)) return false;
    *fx = Dot(v, right_) / (depth * pixel_size_) + half_width_;
    *fy = half_height_ - Dot(v, up_) / (depth * pixel_size_);
    return true;
  }

 private:
  Vec3f eye_, forward_, right_, up_;
  float pixel_size_;  // width of one pixel on the image plane at distance 1
  float half_width_, half_height_;
};

}  // namespace rowtrace
