// The Phong term's x^e, made of IEEE basic operations only, so that it gives the same bits on
// every node. glibc's powf picks its FMA or SSE2 variant by the CPU, and the two differ in
// rare last bits (at e = 200, one base in 8.4 million of (0.5, 1]): a job across nodes of two
// CPU generations would then assemble a frame that one node alone does not give. Like
// specular.h, an unnamed namespace gives each per-ISA renderer file its own copy.
#pragma once

#include <cmath>

namespace rowtrace {
namespace {

// x^e for x > 0 and e >= 0 (0 for x <= 0), within a float's rounding of the true value.
inline float SpecularPower(float x, float e) {
  if (!(x > 0)) return 0;
  if (!(e > 0)) return 1;
  const double base = x;
  // Whole exponents, the usual case: squaring and multiplying, in double.
  if (e <= 4096 && e == static_cast<float>(static_cast<int>(e))) {
    double result = 1, square = base;
    for (unsigned n = static_cast<unsigned>(e); n != 0; n >>= 1) {
      if (n & 1) result *= square;
      square *= square;
    }
    return static_cast<float>(result);
  }
  // exp(e ln x): ln of the mantissa in [sqrt(1/2), sqrt(2)) by the atanh series, exp by
  // Taylor's after taking out the power of two; both err below 1e-12 relative.
  int k = 0;
  double m = std::frexp(base, &k);
  if (m < 0.70710678118654752440) m *= 2, --k;
  const double s = (m - 1) / (m + 1), s2 = s * s;
  const double ln_m =
      2 * s *
      (1 + s2 * (1. / 3 + s2 * (1. / 5 + s2 * (1. / 7 + s2 * (1. / 9 + s2 * (1. / 11 + s2 / 13))))));
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2's high bits: n * it is exact
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  const double t = static_cast<double>(e) * ((k * kLn2Hi + k * kLn2Lo) + ln_m);
  if (t < -110) return 0;  // below the smallest float
  if (t > 90) return INFINITY;
  const double n = std::floor(t * 1.44269504088896340736 + 0.5);
  const double r = (t - n * kLn2Hi) - n * kLn2Lo;  // |r| <= ln 2 / 2
  double p = 1. / 479001600;                        // 1 / 12!
  for (double c : {1. / 39916800, 1. / 3628800, 1. / 362880, 1. / 40320, 1. / 5040, 1. / 720,
                   1. / 120, 1. / 24, 1. / 6, 1. / 2, 1., 1.})
    p = p * r + c;
  return static_cast<float>(std::ldexp(p, static_cast<int>(n)));
}

}  // namespace
}  // namespace rowtrace
