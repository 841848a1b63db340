// For the texture tests: a PNG file's bytes, encoded by stb_image_write.
#pragma once

#include <stb_image_write.h>

#include <cstdint>
#include <string>
#include <vector>

namespace rowtrace {

inline std::string Png(int w, int h, int channels, const std::vector<uint8_t>& texels) {
  std::string out;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                                   static_cast<size_t>(size));
      },
      &out, w, h, channels, texels.data(), w * channels);
  return out;
}

}  // namespace rowtrace
