// Image quality against a reference, on the 8-bit display encoding that a viewer sees.
#pragma once

#include <cstdint>

#include "core/image.h"

namespace rowtrace {

struct ImageComparison {
  int width = 0, height = 0;
  double mse = 0;            // mean squared difference over all R, G, B values (0..255 units)
  double psnr = 0;           // dB, 10 log10(255^2 / mse); +inf for identical images
  double ssim = 1;           // mean SSIM of the luminance (Wang et al. 2004)
  int max_difference = 0;    // largest difference of one channel, 0..255
  uint64_t pixels_over = 0;  // pixels with some channel differing by more than kDiffThreshold
};

// The "differs" threshold of ImageComparison::pixels_over, in 8-bit units.
constexpr int kDiffThreshold = 8;

// Compares `test` against `reference`, both encoded to 8-bit sRGB first. Throws InputError
// when the sizes differ.
ImageComparison CompareImages(const Image& reference, const Image& test);

// SSIM of two luminance planes (0..255) of width x height: Gaussian window 11 x 11 with
// sigma 1.5, K1 = 0.01, K2 = 0.03, L = 255, averaged over every window that fits inside the
// image; an image smaller than the window is one window with its plain statistics.
double Ssim(const float* a, const float* b, int width, int height);

// 8-bit luminance of each pixel (Rec. 601 weights on the display values).
void Luminance8(const Image& image, float* out);

// |reference - test| per channel, scaled by 8 and clamped, as an image to look at.
Image DifferenceImage(const Image& reference, const Image& test);

}  // namespace rowtrace
