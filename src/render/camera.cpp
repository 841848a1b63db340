#include "render/camera.h"

#include <cmath>

namespace rowtrace {

CameraModel::CameraModel(const Camera& camera, int width, int height)
    : eye_(camera.eye), half_width_(0.5f * width), half_height_(0.5f * height) {
  forward_ = Normalize(camera.look_at - camera.eye);
  right_ = Normalize(camera.left_handed ? Cross(camera.up, forward_) : Cross(forward_, camera.up));
  up_ = camera.left_handed ? Cross(forward_, right_) : Cross(right_, forward_);
  const double half_angle = Radians(camera.fov_degrees * 0.5);
  // The angle spans either the whole image height or the distance between the centres of
  // the top and bottom rows (one pixel less).
  const double span = camera.fov_between_pixel_centres ? std::max(1, height - 1) : height;
  pixel_size_ = static_cast<float>(2.0 * std::tan(half_angle) / span);
}

}  // namespace rowtrace
