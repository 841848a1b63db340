#include "image/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"

namespace rowtrace {

namespace {

void CheckSizes(const Image& a, const Image& b) {
  if (a.width() != b.width() || a.height() != b.height())
    throw InputError("images differ in size: " + std::to_string(a.width()) + "x" +
                     std::to_string(a.height()) + " and " + std::to_string(b.width()) + "x" +
                     std::to_string(b.height()));
}

}  // namespace

void Luminance8(const Image& image, float* out) {
  const std::vector<RGB>& px = image.pixels();
  for (size_t i = 0; i < px.size(); ++i) {
    const Display8 d = ToDisplay8(px[i]);
    out[i] = 0.299f * d.r + 0.587f * d.g + 0.114f * d.b;
  }
}

double Ssim(const float* a, const float* b, int width, int height) {
  constexpr double kL = 255, kC1 = (0.01 * kL) * (0.01 * kL), kC2 = (0.03 * kL) * (0.03 * kL);
  auto ssim = [&](double mu_a, double mu_b, double var_a, double var_b, double cov) {
    return ((2 * mu_a * mu_b + kC1) * (2 * cov + kC2)) /
           ((mu_a * mu_a + mu_b * mu_b + kC1) * (var_a + var_b + kC2));
  };
  constexpr int kWin = 11, kHalf = 5;
  if (width < kWin || height < kWin) {
    const double n = static_cast<double>(width) * height;
    double sa = 0, sb = 0;
    for (int i = 0; i < width * height; ++i) {
      sa += a[i];
      sb += b[i];
    }
    const double ma = sa / n, mb = sb / n;
    double va = 0, vb = 0, cv = 0;
    for (int i = 0; i < width * height; ++i) {
      va += (a[i] - ma) * (a[i] - ma);
      vb += (b[i] - mb) * (b[i] - mb);
      cv += (a[i] - ma) * (b[i] - mb);
    }
    return ssim(ma, mb, va / n, vb / n, cv / n);
  }
  double g[kWin], gsum = 0;
  for (int i = 0; i < kWin; ++i) {
    const double d = i - kHalf;
    g[i] = std::exp(-d * d / (2 * 1.5 * 1.5));
    gsum += g[i];
  }
  for (double& v : g) v /= gsum;
  // Separable filtering of a, b, a^2, b^2 and ab: first along rows (valid part only), then
  // down the columns.
  const int ow = width - kWin + 1, oh = height - kWin + 1;
  std::vector<double> h(static_cast<size_t>(5) * ow * height);
  auto hp = [&](int k, int x, int y) -> double& {
    return h[(static_cast<size_t>(k) * height + y) * ow + x];
  };
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < ow; ++x) {
      double s[5] = {0, 0, 0, 0, 0};
      for (int i = 0; i < kWin; ++i) {
        const double va = a[static_cast<size_t>(y) * width + x + i],
                     vb = b[static_cast<size_t>(y) * width + x + i];
        s[0] += g[i] * va;
        s[1] += g[i] * vb;
        s[2] += g[i] * va * va;
        s[3] += g[i] * vb * vb;
        s[4] += g[i] * va * vb;
      }
      for (int k = 0; k < 5; ++k) hp(k, x, y) = s[k];
    }
  double total = 0;
  for (int y = 0; y < oh; ++y)
    for (int x = 0; x < ow; ++x) {
      double s[5] = {0, 0, 0, 0, 0};
      for (int i = 0; i < kWin; ++i)
        for (int k = 0; k < 5; ++k) s[k] += g[i] * hp(k, x, y + i);
      total += ssim(s[0], s[1], s[2] - s[0] * s[0], s[3] - s[1] * s[1], s[4] - s[0] * s[1]);
    }
  return total / (static_cast<double>(ow) * oh);
}

ImageComparison CompareImages(const Image& reference, const Image& test) {
  CheckSizes(reference, test);
  ImageComparison c;
  c.width = reference.width();
  c.height = reference.height();
  const size_t n = reference.pixels().size();
  double sum_sq = 0;
  for (size_t i = 0; i < n; ++i) {
    const Display8 a = ToDisplay8(reference.pixels()[i]);
    const Display8 b = ToDisplay8(test.pixels()[i]);
    const int d[3] = {std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)};
    const int m = std::max({d[0], d[1], d[2]});
    c.max_difference = std::max(c.max_difference, m);
    if (m > kDiffThreshold) ++c.pixels_over;
    sum_sq += static_cast<double>(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  }
  c.mse = n ? sum_sq / (3.0 * static_cast<double>(n)) : 0;
  c.psnr = c.mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / c.mse)
                     : std::numeric_limits<double>::infinity();
  if (n) {
    std::vector<float> la(n), lb(n);
    Luminance8(reference, la.data());
    Luminance8(test, lb.data());
    c.ssim = Ssim(la.data(), lb.data(), c.width, c.height);
  }
  return c;
}

Image DifferenceImage(const Image& reference, const Image& test) {
  CheckSizes(reference, test);
  Image out(reference.width(), reference.height());
  auto channel = [](uint8_t a, uint8_t b) {
    return DecodeDisplay8(static_cast<uint8_t>(std::min(255, 8 * std::abs(a - b))));
  };
  for (int y = 0; y < out.height(); ++y)
    for (int x = 0; x < out.width(); ++x) {
      const Display8 a = ToDisplay8(reference.at(x, y)), b = ToDisplay8(test.at(x, y));
      out.at(x, y) = RGB(channel(a.r, b.r), channel(a.g, b.g), channel(a.b, b.b));
    }
  return out;
}

}  // namespace rowtrace
