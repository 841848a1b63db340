#include "render/camera.h"

#include <algorithm>
#include <cmath>

namespace rowtrace {

CameraModel::CameraModel(const Camera& camera, int width, int height)
    : projection_(camera.projection), eye_(camera.eye) {
  forward_ = Normalize(camera.look_at - camera.eye);
  right_ = Normalize(camera.left_handed ? Cross(camera.up, forward_) : Cross(forward_, camera.up));
  up_ = camera.left_handed ? Cross(forward_, right_) : Cross(right_, forward_);
  if (projection_ == Projection::kPinhole) {
    half_width_ = 0.5f * width;
    half_height_ = 0.5f * height;
    const double half_angle = Radians(camera.fov_degrees * 0.5);
    // The angle spans either the whole image height or the distance between the centres of
    // the top and bottom rows (one pixel less).
    const double span = camera.fov_between_pixel_centres ? std::max(1, height - 1) : height;
    pixel_size_ = static_cast<float>(2.0 * std::tan(half_angle) / span);
    aperture_ = camera.aperture;
    focal_distance_ = camera.focal_distance;
    lens_x_ = right_ * (0.5f * camera.aperture);  // the lens's radius along right and up
    lens_y_ = up_ * (0.5f * camera.aperture);
    return;
  }
  // Tachyon's image plane: the window at distance 1, 1 / zoom high, or the frustum given.
  // Its frame is Tachyon's, left-handed, from the view and up directions.
  up_ = Normalize(Cross(forward_, right_));
  double left, right, bottom, top;
  if (camera.frustum) {
    left = camera.window[0], right = camera.window[1];
    bottom = camera.window[2], top = camera.window[3];
  } else {
    const double px = (static_cast<double>(width) / height) / camera.aspect / camera.zoom;
    const double py = 1.0 / camera.zoom;
    left = -px / 2, right = px / 2, bottom = -py / 2, top = py / 2;
  }
  const double px = right - left, py = top - bottom;
  // Tachyon samples pixel column x (from 1, the left) at left + x px / W, and row y (from 1,
  // the bottom) at bottom + y py / H: film position fx is column fx + 0.5, fy is row
  // H - fy + 0.5.
  const double col0 = 0.5, row0 = height + 0.5;
  auto vec = [](double x, double y, double z) {
    return Vec3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  };
  const double ru = px / width, rv = py / height;
  auto along = [&](double a, double b, double c) {
    // a forward + b right + c up, in double.
    return vec(a * forward_.x + b * right_.x + c * up_.x, a * forward_.y + b * right_.y + c * up_.y,
               a * forward_.z + b * right_.z + c * up_.z);
  };
  switch (projection_) {
    case Projection::kPerspective:
      corner_ = along(1, left + col0 * ru, bottom + row0 * rv);
      step_x_ = along(0, ru, 0);
      step_y_ = along(0, 0, -rv);
      aperture_ = camera.aperture;
      focal_distance_ = camera.focal_distance;
      lens_x_ = right_ * static_cast<float>(camera.aperture * px);
      lens_y_ = up_ * static_cast<float>(camera.aperture * py);
      break;
    case Projection::kOrthographic: {
      const Vec3f offset = along(0, left + col0 * ru, bottom + row0 * rv);
      corner_ = eye_ + offset;
      step_x_ = along(0, ru, 0);
      step_y_ = along(0, 0, -rv);
      break;
    }
    case Projection::kFisheye:
      angle_x_ = static_cast<float>(left + col0 * ru);
      angle_step_x_ = static_cast<float>(ru);
      angle_y_ = static_cast<float>(bottom + row0 * rv);
      angle_step_y_ = static_cast<float>(-rv);
      break;
    case Projection::kPinhole:
      break;
  }
}

}  // namespace rowtrace
