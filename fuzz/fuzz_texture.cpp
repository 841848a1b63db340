// libFuzzer harness: the input is an image file as an OBJ's map_Kd or a JSON scene's image
// names it (PNG, JPEG, binary PPM/PGM, TGA, or anything else stb_image tries). Decoding
// must give a texture of the size it claims, within the limit it was given, or an
// InputError naming the file; sampling the texture anywhere must give finite values in
// range.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

#include "core/error.h"
#include "scene/texture.h"

namespace {

// 2048 x 2048: a legitimately large image decodes within the fuzzer's memory limit.
constexpr int64_t kFuzzMaxTexels = int64_t{2048} * 2048;

[[noreturn]] void Fail(const char* what) {
  std::fprintf(stderr, "fuzz_texture: %s\n", what);
  std::abort();
}

// Within [0, 1], give or take the rounding of a bilinear blend; false for NaN.
bool InRange(float x) { return x >= 0 && x <= 1 + 1e-6f; }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace rowtrace;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  Texture t;
  try {
    t = DecodeTexture(bytes, "fuzz.png", "fuzz.mtl:2", kFuzzMaxTexels);
  } catch (const InputError& e) {
    if (std::string(e.what()).rfind("fuzz.mtl:2: texture 'fuzz.png'", 0) != 0)
      Fail("an error that does not name the file");
    return 0;
  }
  if (t.width <= 0 || t.height <= 0 || int64_t{t.width} * t.height > kFuzzMaxTexels)
    Fail("a texture of a bad size");
  if (t.rgba.size() != 4 * static_cast<size_t>(t.width) * static_cast<size_t>(t.height))
    Fail("a texture whose texels do not match its size");

  constexpr float kInf = std::numeric_limits<float>::infinity();
  constexpr float kMax = std::numeric_limits<float>::max();
  const float coords[] = {0.0f,
                          -0.0f,
                          0.5f,
                          1.0f,
                          std::nextafter(1.0f, 0.0f),
                          std::nextafter(0.0f, -1.0f),  // the smallest negative denormal
                          -1e-7f,
                          0.25f / static_cast<float>(t.width),
                          -3.75f,
                          1e7f + 0.5f,
                          -1e30f,
                          1e30f,
                          kMax,
                          -kMax,
                          kInf,
                          -kInf,
                          std::numeric_limits<float>::quiet_NaN()};
  for (float u : coords)
    for (float v : coords) {
      const RGB c = t.ColorAt(u, v);
      const float a = t.AlphaAt(u, v);
      if (!(InRange(c.r) && InRange(c.g) && InRange(c.b))) Fail("a colour outside [0, 1]");
      if (!InRange(a)) Fail("an opacity outside [0, 1]");
    }
  return 0;
}
