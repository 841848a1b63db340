// The camera model: maps a position on the film (in pixels, y down) to a primary ray, and
// a point of the scene back to the film. One class for every projection (scene.h's
// Projection), chosen by the scene's camera; the projection is a switch, not a virtual
// call, so that each sample's ray is made inline in the sampling loops.
#pragma once

#include <cmath>

#include "core/ray.h"
#include "scene/scene.h"

namespace rowtrace {

class CameraModel {
 public:
  CameraModel(const Camera& camera, int width, int height);

  // (fx, fy) in pixel units: (0, 0) is the top-left corner of the image, (x + 0.5, y + 0.5)
  // the centre of pixel (x, y). (lens_u, lens_v) in [0, 1)^2 picks the point of the lens
  // the ray leaves, for a camera with an aperture; (0.5, 0.5) is its centre. The direction
  // is not normalised.
  Ray GenerateRay(float fx, float fy, float lens_u = 0.5f, float lens_v = 0.5f) const {
    switch (projection_) {
      case Projection::kPinhole: {
        const float sx = (fx - half_width_) * pixel_size_;
        const float sy = (half_height_ - fy) * pixel_size_;
        const Vec3f through = forward_ + right_ * sx + up_ * sy;  // at distance 1
        if (aperture_ == 0) return Ray{eye_, through, 0.0f, INFINITY};
        // A round lens, by Shirley and Chiu's concentric map: area for area, strata kept,
        // and (0.5, 0.5) the centre.
        const float a = 2 * lens_u - 1, b = 2 * lens_v - 1;
        float lx = 0, ly = 0;
        if (a != 0 || b != 0) {
          const bool outer_a = std::abs(a) > std::abs(b);
          const float r = outer_a ? a : b;
          const float phi = outer_a ? 0.78539816f * (b / a) : 1.57079633f - 0.78539816f * (a / b);
          lx = r * std::cos(phi);
          ly = r * std::sin(phi);
        }
        const Vec3f org = eye_ + lens_x_ * lx + lens_y_ * ly;
        return Ray{org, eye_ + through * focal_distance_ - org, 0.0f, INFINITY};
      }
      case Projection::kPerspective: {
        const Vec3f through = corner_ + step_x_ * fx + step_y_ * fy;  // at distance 1
        if (aperture_ == 0) return Ray{eye_, through, 0.0f, INFINITY};
        // A square lens, as Tachyon's; the ray meets the lens's centre ray at the focus.
        const Vec3f org = eye_ + lens_x_ * (lens_u - 0.5f) + lens_y_ * (lens_v - 0.5f);
        return Ray{org, eye_ + through * focal_distance_ - org, 0.0f, INFINITY};
      }
      case Projection::kOrthographic:
        return Ray{corner_ + step_x_ * fx + step_y_ * fy, forward_, 0.0f, INFINITY};
      case Projection::kFisheye: {
        const float ax = angle_x_ + angle_step_x_ * fx, ay = angle_y_ + angle_step_y_ * fy;
        const float c = std::cos(ay);
        return Ray{eye_,
                   forward_ * (c * std::cos(ax)) + right_ * (c * std::sin(ax)) + up_ * std::sin(ay),
                   0.0f, INFINITY};
      }
    }
    return Ray{eye_, forward_, 0.0f, INFINITY};
  }

  // Whether every ray leaves one eye along a straight projection of the film (pinhole and
  // perspective without a lens), which Project inverts.
  bool CentralProjection() const {
    return (projection_ == Projection::kPinhole || projection_ == Projection::kPerspective) &&
           aperture_ == 0;
  }
  // Whether rays leave a lens, and GenerateRay reads (lens_u, lens_v).
  bool HasLens() const { return aperture_ > 0; }

  // Where point `p` appears on the film, as GenerateRay's (fx, fy); false when `p` does not
  // lie in front of the eye, or the camera has no CentralProjection.
  bool Project(const Vec3f& p, float* fx, float* fy) const {
    if (!CentralProjection()) return false;
    const Vec3f v = p - eye_;
    const float depth = Dot(v, forward_);
    if (!(depth > 0)) return false;
    if (projection_ == Projection::kPinhole) {
      *fx = Dot(v, right_) / (depth * pixel_size_) + half_width_;
      *fy = half_height_ - Dot(v, up_) / (depth * pixel_size_);
      return true;
    }
    // The point on the plane at distance 1, then the film position whose ray passes it.
    const Vec3f q = v * (1.0f / depth) - corner_;
    *fx = Dot(q, step_x_) / Dot(step_x_, step_x_);
    *fy = Dot(q, step_y_) / Dot(step_y_, step_y_);
    return true;
  }

 private:
  Projection projection_;
  Vec3f eye_, forward_, right_, up_;
  // kPinhole: rowtrace's own.
  float pixel_size_ = 0;  // width of one pixel on the image plane at distance 1
  float half_width_ = 0, half_height_ = 0;
  // Tachyon's: the ray (or, orthographic, its origin) through film position (fx, fy) is
  // corner_ + fx step_x_ + fy step_y_, the fisheye's angles likewise.
  Vec3f corner_, step_x_, step_y_;
  Vec3f lens_x_, lens_y_;  // kPerspective: the lens's sides; kPinhole: its radii
  float aperture_ = 0, focal_distance_ = 1;
  float angle_x_ = 0, angle_y_ = 0, angle_step_x_ = 0, angle_step_y_ = 0;
};

}  // namespace rowtrace
