#include "image/metrics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace rowtrace {
namespace {

Image Pattern(int w, int h, int offset) {
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int v = 40 + (x * 7 + y * 13) % 160;  // every channel within 20..200 before the offset
      img.at(x, y) = RGB(DecodeDisplay8(static_cast<uint8_t>(v + offset)),
                         DecodeDisplay8(static_cast<uint8_t>(v / 2 + offset)),
                         DecodeDisplay8(static_cast<uint8_t>(220 - v + offset)));
    }
  return img;
}

TEST(Metrics, IdenticalImages) {
  const Image a = Pattern(40, 30, 0);
  const ImageComparison c = CompareImages(a, a);
  EXPECT_TRUE(std::isinf(c.psnr));
  EXPECT_EQ(c.mse, 0);
  EXPECT_DOUBLE_EQ(c.ssim, 1.0);
  EXPECT_EQ(c.max_difference, 0);
  EXPECT_EQ(c.pixels_over, 0u);
}

TEST(Metrics, ConstantOffsetHasAnalyticPsnr) {
  // Every channel off by d: MSE = d^2, PSNR = 20 log10(255 / d).
  for (int d : {1, 4, 9}) {
    const ImageComparison c = CompareImages(Pattern(40, 30, 0), Pattern(40, 30, d));
    EXPECT_DOUBLE_EQ(c.mse, static_cast<double>(d * d)) << d;
    EXPECT_NEAR(c.psnr, 20 * std::log10(255.0 / d), 1e-9) << d;
    EXPECT_EQ(c.max_difference, d);
    EXPECT_EQ(c.pixels_over, d > kDiffThreshold ? 1200u : 0u) << d;
    EXPECT_LT(c.ssim, 1.0);
    EXPECT_GT(c.ssim, 0.9);
  }
}

TEST(Metrics, SsimOfAConstantShiftIsItsLuminanceTerm) {
  // A flat image shifted by d: variances vanish, SSIM = (2 mu1 mu2 + C1) / (mu1^2 + mu2^2 + C1).
  std::vector<float> a(30 * 20, 100.0f), b(30 * 20, 110.0f);
  const double c1 = (0.01 * 255) * (0.01 * 255);
  EXPECT_NEAR(Ssim(a.data(), b.data(), 30, 20),
              (2 * 100.0 * 110 + c1) / (100.0 * 100 + 110.0 * 110 + c1), 1e-12);
  // Smaller than the window: the plain statistics of the whole image.
  EXPECT_NEAR(Ssim(a.data(), b.data(), 5, 5),
              (2 * 100.0 * 110 + c1) / (100.0 * 100 + 110.0 * 110 + c1), 1e-12);
}

TEST(Metrics, SizesMustAgree) { EXPECT_THROW(CompareImages(Image(4, 4), Image(4, 5)), InputError); }

TEST(Metrics, DifferenceImageScalesByEight) {
  const Image d = DifferenceImage(Pattern(8, 8, 0), Pattern(8, 8, 3));
  const Display8 p = ToDisplay8(d.at(2, 3));
  EXPECT_EQ(p.r, 24);
  EXPECT_EQ(p.g, 24);
  EXPECT_EQ(p.b, 24);
}

}  // namespace
}  // namespace rowtrace
