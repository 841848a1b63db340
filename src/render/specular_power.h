// The Phong term's x^e, with the same bits on every node. glibc's powf picks its FMA or SSE2
// variant by the CPU, and the two differ in rare last bits (at e = 200, one base in 8.4
// million of (0.5, 1]): a job across nodes of two CPU generations would then assemble a frame
// that one node alone does not give. This one is made of operations that IEEE rounds exactly
// one way, fused multiply-adds included (hardware ones where the ISA has them, libm's exact
// software ones under SSE4.2). Like specular.h, an unnamed namespace gives each per-ISA
// renderer file its own copy.
#pragma once

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>

namespace rowtrace {
namespace {

namespace specular_power {

constexpr int kLogCells = 64;  // table cells in an octave of the logarithm's argument
constexpr int kExpCells = 32;  // and of the exponential's
constexpr double kLn2 = 0.69314718055994530942;

// Series for the tables, which the compiler evaluates: ln(c) for c in [1, 2) by atanh's,
// exp(r) for |r| < 1 by Taylor's, each to below a double's rounding.
constexpr double SeriesLn(double c) {
  const double s = (c - 1) / (c + 1), s2 = s * s;
  double sum = 0, power = s;
  for (int k = 1; k < 40; k += 2, power *= s2) sum += power / k;
  return 2 * sum;
}
constexpr double SeriesExp(double r) {
  double sum = 1, term = 1;
  for (int k = 1; k < 30; ++k) sum += (term *= r / k);
  return sum;
}

struct Tables {
  std::array<double, kLogCells> inv_center{}, log2_center{};
  // 2^(j / 32)'s bits less j << 47, so that adding n << 47 (n = 32 q + j) makes 2^(n / 32).
  std::array<uint64_t, kExpCells> exp2_bits{};
  constexpr Tables() {
    for (int i = 0; i < kLogCells; ++i) {
      const double center = 1 + (i + 0.5) / kLogCells;  // of cell i of the mantissa's [1, 2)
      inv_center[i] = 1 / center;
      log2_center[i] = SeriesLn(center) / kLn2;
    }
    for (int j = 0; j < kExpCells; ++j)
      exp2_bits[j] = std::bit_cast<uint64_t>(SeriesExp(j * kLn2 / kExpCells)) -
                     (static_cast<uint64_t>(j) << 47);
  }
};
constexpr Tables kTables;

}  // namespace specular_power

// A base at or below which SpecularPower(x, e) is 0, the power lying below the normal
// floats: 2^(-126 / e), less a millionth, far more than the error of the power's logarithm
// (below 1e-11 of it). 0 for e <= 0, whose power is 1.
inline float SpecularPowerFloor(float e) {
  if (!(e > 0)) return 0;
  return static_cast<float>(std::exp2(-126.0 / static_cast<double>(e)) * (1 - 1e-6));
}

// x^e for x > 0 and e >= 0 (0 for x <= 0), within a float's rounding of the true value:
// 2^(e log2 x), log2 from a table of 64 cells an octave and a series in the cell, 2^y from a
// table of 32 and a series, in double. The series err below 1e-11 relative for e up to 1000.
inline float SpecularPower(float x, float e) {
  using namespace specular_power;
  if (!(x > 0)) return 0;
  if (!(e > 0)) return 1;
  // x = 2^k m with m in [1, 2); a float is normal as a double, so its bits give both.
  const uint64_t bits = std::bit_cast<uint64_t>(static_cast<double>(x));
  const int k = static_cast<int>(bits >> 52) - 1023;
  const int cell = static_cast<int>(bits >> (52 - 6)) & (kLogCells - 1);
  const double m =
      std::bit_cast<double>((bits & ((uint64_t{1} << 52) - 1)) | (uint64_t{1023} << 52));
  const double z = std::fma(m, kTables.inv_center[cell], -1);  // |z| < 1 / 128
  constexpr double l1 = 1 / kLn2, l2 = -l1 / 2, l3 = l1 / 3, l4 = -l1 / 4, l5 = l1 / 5;
  const double log2_1pz =
      z * std::fma(z, std::fma(z, std::fma(z, std::fma(z, l5, l4), l3), l2), l1);
  const double y = static_cast<double>(e) * ((k + kTables.log2_center[cell]) + log2_1pz);
  if (y < -160) return 0;                         // below the smallest float
  if (y > 130) return static_cast<float>(1e300);  // infinite as a float
  // y = n / 32 + r: adding 1.5 * 2^47 rounds y to 32nds and leaves n in the low bits.
  constexpr double kShift = 0x1.8p52 / kExpCells;
  const double shifted = y + kShift;
  const uint64_t n_bits = std::bit_cast<uint64_t>(shifted);
  const double r = y - (shifted - kShift);  // |r| <= 1 / 64
  constexpr double e1 = kLn2, e2 = e1 * kLn2 / 2, e3 = e2 * kLn2 / 3, e4 = e3 * kLn2 / 4;
  const double two_r = std::fma(r, std::fma(r, std::fma(r, std::fma(r, e4, e3), e2), e1), 1);
  const double scale =
      std::bit_cast<double>(kTables.exp2_bits[n_bits % kExpCells] + (n_bits << 47));
  // Below the normal floats, 0: a thread that flushes denormals (Embree and TBB set that on
  // theirs) would make it 0 anyway, and a pixel may not depend on the thread that shades it.
  const double power = scale * two_r;
  return power < 0x1p-126 ? 0.0f : static_cast<float>(power);
}

}  // namespace
}  // namespace rowtrace
