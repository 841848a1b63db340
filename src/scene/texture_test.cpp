#include "scene/texture.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"
#include "scene/png_bytes_test.h"

namespace rowtrace {
namespace {

std::string ErrorOf(const std::string& bytes) {
  try {
    DecodeTexture(bytes, "t.png", "a.mtl:3");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// A 2x1 image, black and white: texel centres sit at u = 1/4 and 3/4; between them the
// colour is blended in linear light, not in the file's sRGB values.
TEST(Texture, BilinearInLinearLightAndRepeating) {
  const Texture t = DecodeTexture(Png(2, 1, 3, {0, 0, 0, 255, 255, 255}), "t.png", "here");
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 1);
  EXPECT_TRUE(t.grey_alpha);
  EXPECT_EQ(t.ColorAt(0.25f, 0.5f), RGB(0));
  EXPECT_EQ(t.ColorAt(0.75f, 0.5f), RGB(1));
  EXPECT_NEAR(t.ColorAt(0.5f, 0.5f).r, 0.5f, 1e-6f);
  EXPECT_NEAR(t.ColorAt(0.375f, 0.5f).g, 0.25f, 1e-6f);
  // The image repeats: u = 1.25 and -0.75 are u = 0.25; u = 0 lies between the two
  // texels, across the wrap.
  EXPECT_EQ(t.ColorAt(1.25f, 0.5f), RGB(0));
  EXPECT_EQ(t.ColorAt(-0.75f, 7.5f), RGB(0));
  EXPECT_NEAR(t.ColorAt(0.0f, 0.5f).b, 0.5f, 1e-6f);
}

// Rows run from the top of the image, v from its bottom; a mid grey decodes from sRGB.
TEST(Texture, VCountsFromTheBottomAndColoursDecode) {
  const Texture t = DecodeTexture(Png(1, 2, 4, {188, 0, 0, 255, 0, 0, 255, 0}), "t.png", "here");
  EXPECT_FALSE(t.grey_alpha);
  EXPECT_NEAR(t.ColorAt(0.5f, 0.75f).r, DecodeDisplay8(188), 1e-7f);  // the top row
  EXPECT_NEAR(t.ColorAt(0.5f, 0.75f).r, 0.5f, 0.01f);
  EXPECT_EQ(t.ColorAt(0.5f, 0.25f), RGB(0, 0, 1));
  EXPECT_EQ(t.AlphaAt(0.5f, 0.75f), 1.0f);
  EXPECT_EQ(t.AlphaAt(0.5f, 0.25f), 0.0f);
  EXPECT_NEAR(t.AlphaAt(0.5f, 0.5f), 0.5f, 1e-6f);
}

TEST(Texture, GreyImagesCutOutByTheirValue) {
  const Texture t = DecodeTexture(Png(2, 1, 1, {0, 255}), "t.png", "here");
  EXPECT_TRUE(t.grey_alpha);
  EXPECT_EQ(t.AlphaAt(0.25f, 0.5f), 0.0f);
  EXPECT_EQ(t.AlphaAt(0.75f, 0.5f), 1.0f);
}

TEST(Texture, RefusesGarbageAndImagesTooLarge) {
  EXPECT_EQ(ErrorOf("not an image"), "a.mtl:3: texture 't.png': cannot decode: unknown image type");
  // A PNG whose header claims 9000 x 9000 texels: refused from the header, before decoding.
  std::string big = Png(1, 1, 1, {0});
  const unsigned char dims[8] = {0, 0, 0x23, 0x28, 0, 0, 0x23, 0x28};  // 9000, big-endian
  big.replace(16, 8, reinterpret_cast<const char*>(dims), 8);
  EXPECT_EQ(ErrorOf(big),
            "a.mtl:3: texture 't.png' is 9000x9000: too large (at most 67108864 texels)");
  // 100000 x 100000: stb refuses it in its header check and then reports the last format
  // it tried; the size still reaches the message.
  const unsigned char huge[8] = {0, 0x01, 0x86, 0xa0, 0, 0x01, 0x86, 0xa0};
  big.replace(16, 8, reinterpret_cast<const char*>(huge), 8);
  EXPECT_EQ(ErrorOf(big),
            "a.mtl:3: texture 't.png' is 100000x100000: too large (at most 67108864 texels)");
  // Cut off after its header: stb gives no reason of its own.
  EXPECT_EQ(ErrorOf(Png(2, 2, 3, std::vector<uint8_t>(12, 0)).substr(0, 33)),
            "a.mtl:3: texture 't.png': cannot decode: the file is cut off or corrupt");
}

}  // namespace
}  // namespace rowtrace
