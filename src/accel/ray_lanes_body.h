// A packet of rays turned into one vector per field, for the code built once per ISA
// (flat_kernels_body.h, embree_packets_body.h); only their per-ISA files may include it.
// Everything here is in an unnamed namespace: built for one ISA, it must not be shared by
// name with code built for another.
#pragma once

#include <immintrin.h>

#include <cstring>

#include "core/ray.h"

namespace rowtrace {
namespace {

// Eight lanes as one value (GCC's vector extension).
typedef float Floats __attribute__((vector_size(32)));

// The fields of a packet's rays in Ray's order: origin x, y, z, direction x, y, z, tnear,
// tfar, each eight lanes; lanes past `count` repeat ray 0. A ray is eight floats, so this is
// an 8x8 transpose: eight loads and shuffles, where a loop over the lanes compiles to
// gathers.
static_assert(sizeof(Ray) == 8 * sizeof(float), "a ray is eight floats");
inline void RayFields(const Ray* rays, int count, Floats* const field[8]) {
  Ray padded[8];
  if (count < 8) {
    for (int i = 0; i < 8; ++i) padded[i] = rays[i < count ? i : 0];
    rays = padded;
  }
  const auto* f = reinterpret_cast<const float*>(rays);
#ifdef __AVX__
  __m256 r[8], t[8];
  for (int i = 0; i < 8; ++i) r[i] = _mm256_loadu_ps(f + 8 * i);
  for (int i = 0; i < 8; i += 2) {
    t[i] = _mm256_unpacklo_ps(r[i], r[i + 1]);
    t[i + 1] = _mm256_unpackhi_ps(r[i], r[i + 1]);
  }
  for (int g = 0; g < 8; g += 4) {  // fields k and k + 4 of rays g to g + 3
    r[g] = _mm256_shuffle_ps(t[g], t[g + 2], _MM_SHUFFLE(1, 0, 1, 0));
    r[g + 1] = _mm256_shuffle_ps(t[g], t[g + 2], _MM_SHUFFLE(3, 2, 3, 2));
    r[g + 2] = _mm256_shuffle_ps(t[g + 1], t[g + 3], _MM_SHUFFLE(1, 0, 1, 0));
    r[g + 3] = _mm256_shuffle_ps(t[g + 1], t[g + 3], _MM_SHUFFLE(3, 2, 3, 2));
  }
  for (int k = 0; k < 4; ++k) {
    *field[k] = reinterpret_cast<Floats>(_mm256_permute2f128_ps(r[k], r[k + 4], 0x20));
    *field[k + 4] = reinterpret_cast<Floats>(_mm256_permute2f128_ps(r[k], r[k + 4], 0x31));
  }
#else
  for (int g = 0; g < 8; g += 4) {    // rays g to g + 3
    for (int h = 0; h < 8; h += 4) {  // fields h to h + 3
      __m128 r0 = _mm_loadu_ps(f + 8 * g + h), r1 = _mm_loadu_ps(f + 8 * (g + 1) + h);
      __m128 r2 = _mm_loadu_ps(f + 8 * (g + 2) + h), r3 = _mm_loadu_ps(f + 8 * (g + 3) + h);
      _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
      std::memcpy(&(*field[h])[g], &r0, 16), std::memcpy(&(*field[h + 1])[g], &r1, 16);
      std::memcpy(&(*field[h + 2])[g], &r2, 16), std::memcpy(&(*field[h + 3])[g], &r3, 16);
    }
  }
#endif
}

}  // namespace
}  // namespace rowtrace
