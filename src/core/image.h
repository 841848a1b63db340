// A float RGB image in linear radiance, row-major with row 0 at the top.
#pragma once

#include <cstddef>
#include <vector>

#include "core/color.h"

namespace rowtrace {

class Image {
 public:
  Image() = default;
  Image(int width, int height)
      : width_(width), height_(height), pixels_(static_cast<size_t>(width) * height) {}

  int width() const { return width_; }
  int height() const { return height_; }
  RGB& at(int x, int y) { return pixels_[static_cast<size_t>(y) * width_ + x]; }
  const RGB& at(int x, int y) const { return pixels_[static_cast<size_t>(y) * width_ + x]; }
  RGB* row(int y) { return pixels_.data() + static_cast<size_t>(y) * width_; }
  const RGB* row(int y) const { return pixels_.data() + static_cast<size_t>(y) * width_; }
  const std::vector<RGB>& pixels() const { return pixels_; }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<RGB> pixels_;
};

}  // namespace rowtrace
