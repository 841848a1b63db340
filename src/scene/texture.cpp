#include "scene/texture.h"

#include <stb_image.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>

#include "core/error.h"

namespace rowtrace {

namespace {

// The four texels around (u, v) and the weights between them: texel centres at half
// integers, wrapping at the edges.
struct Footprint {
  size_t at[4];  // byte offsets of the texels: (x0, y0), (x1, y0), (x0, y1), (x1, y1)
  float fx, fy;
};

int Wrap(int64_t i, int n) {
  const int64_t m = i % n;
  return static_cast<int>(m < 0 ? m + n : m);
}

Footprint FootprintOf(const Texture& t, float u, float v) {
  // Far outside [0, 1] the fraction keeps few bits; reduce first, in double.
  const double su = (static_cast<double>(u) - std::floor(u)) * t.width - 0.5;
  const double sv = (1.0 - (static_cast<double>(v) - std::floor(v))) * t.height - 0.5;
  const double x0 = std::floor(su), y0 = std::floor(sv);
  Footprint f;
  f.fx = static_cast<float>(su - x0);
  f.fy = static_cast<float>(sv - y0);
  const int xa = Wrap(static_cast<int64_t>(x0), t.width),
            xb = Wrap(static_cast<int64_t>(x0) + 1, t.width);
  const int ya = Wrap(static_cast<int64_t>(y0), t.height),
            yb = Wrap(static_cast<int64_t>(y0) + 1, t.height);
  auto offset = [&](int x, int y) { return 4 * (static_cast<size_t>(y) * t.width + x); };
  f.at[0] = offset(xa, ya);
  f.at[1] = offset(xb, ya);
  f.at[2] = offset(xa, yb);
  f.at[3] = offset(xb, yb);
  return f;
}

float Blend(const float (&c)[4], float fx, float fy) {
  const float top = c[0] + (c[1] - c[0]) * fx;
  const float bottom = c[2] + (c[3] - c[2]) * fx;
  return top + (bottom - top) * fy;
}

}  // namespace

RGB Texture::ColorAt(float u, float v) const {
  if (width <= 0 || height <= 0 || !std::isfinite(u) || !std::isfinite(v)) return RGB(0);
  const Footprint f = FootprintOf(*this, u, v);
  float channel[3][4];
  for (int k = 0; k < 4; ++k)
    for (int c = 0; c < 3; ++c) channel[c][k] = DecodeDisplay8(rgba[f.at[k] + c]);
  return RGB(Blend(channel[0], f.fx, f.fy), Blend(channel[1], f.fx, f.fy),
             Blend(channel[2], f.fx, f.fy));
}

float Texture::AlphaAt(float u, float v) const {
  if (width <= 0 || height <= 0 || !std::isfinite(u) || !std::isfinite(v)) return 1;
  const Footprint f = FootprintOf(*this, u, v);
  const int c = grey_alpha ? 0 : 3;
  float a[4];
  for (int k = 0; k < 4; ++k) a[k] = rgba[f.at[k] + c] / 255.0f;
  return Blend(a, f.fx, f.fy);
}

namespace {

// stb's reason for its last failure; some paths (a file cut off) leave it empty.
std::string StbReason() {
  const char* reason = stbi_failure_reason();
  return reason && *reason ? reason : "the file is cut off or corrupt";
}

}  // namespace

Texture DecodeTexture(const std::string& bytes, const std::string& name, const std::string& where,
                      int64_t max_texels) {
  max_texels = std::min(max_texels, kMaxTextureTexels);
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw InputError(where + ": texture " + Quoted(name) + " is larger than 2 GiB");
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int size = static_cast<int>(bytes.size());
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(data, size, &w, &h, &channels)) {
    // stb tries every format in turn and keeps the last one's reason, "unknown image type",
    // even for a PNG it refused as too large: such a PNG's header gives its size here.
    static const char kPng[] = "\x89PNG\r\n\x1a\n";
    if (bytes.size() >= 24 && bytes.compare(0, 8, kPng, 8) == 0) {
      auto be32 = [&](size_t at) {
        uint32_t v = 0;
        for (size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<uint8_t>(bytes[at + i]);
        return v;
      };
      w = static_cast<int>(std::min<uint32_t>(be32(16), INT32_MAX));
      h = static_cast<int>(std::min<uint32_t>(be32(20), INT32_MAX));
    }
    if (!(w > 0 && h > 0 && int64_t{w} * h > max_texels))
      throw InputError(where + ": texture " + Quoted(name) + ": cannot decode: " + StbReason());
  }
  if (w <= 0 || h <= 0 || int64_t{w} * h > max_texels)
    throw InputError(
        where + ": texture " + Quoted(name) + " is " + std::to_string(w) + "x" + std::to_string(h) +
        ": too large (at most " + std::to_string(max_texels) + " texels" +
        (max_texels < kMaxTextureTexels ? " left for the scene's textures" : "") + ")");
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(data, size, &w, &h, &channels, 4), stbi_image_free);
  if (!pixels)
    throw InputError(where + ": texture " + Quoted(name) + ": cannot decode: " + StbReason());
  Texture t;
  t.name = name;
  t.width = w;
  t.height = h;
  t.grey_alpha = channels == 1 || channels == 3;
  t.rgba.assign(pixels.get(), pixels.get() + 4 * static_cast<size_t>(w) * h);
  return t;
}

}  // namespace rowtrace
