// Owen-scrambled Sobol points, made by hashing (Burley, "Practical Hash-based Owen
// Scrambling", JCGT 2020): the first two Sobol dimensions, each scrambled by its own seed,
// at an index that is itself shuffled by a nested uniform scramble. Every point is a pure
// function of (seed, index), needs no table, and any prefix of 2^k points is stratified in
// each 2D elementary interval; shuffling the index decorrelates dimensions that share an
// index (the lens, a light, the occlusion rays of one sample), so that pairs of dimensions
// can be padded one on another without their patterns aligning.
#pragma once

#include <cstdint>

#include "core/hash_rng.h"

namespace rowtrace {

constexpr uint32_t ReverseBits32(uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

// A permutation of 32-bit words in which each bit depends on itself and the bits below it
// alone (additions and multiplications carry upwards only): on bit-reversed values, that is
// an Owen scramble, each bit flipped by a hash of the bits above it.
constexpr uint32_t UpwardHash(uint32_t x, uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

// An Owen scramble of the fraction x / 2^32 under `seed`.
constexpr uint32_t OwenScramble(uint32_t x, uint32_t seed) {
  return ReverseBits32(UpwardHash(ReverseBits32(x), seed));
}

// Sobol's first dimension (van der Corput's sequence) and second, as 32-bit fractions.
constexpr uint32_t SobolDimension0(uint32_t index) { return ReverseBits32(index); }
constexpr uint32_t SobolDimension1(uint32_t index) {
  uint32_t r = 0;
  for (uint32_t v = 1u << 31; index != 0; index >>= 1, v ^= v >> 1)
    if (index & 1u) r ^= v;
  return r;
}

struct UnitPoint2 {
  float u, v;  // in [0, 1)
};

// A 32-bit fraction as a float in [0, 1): its top 24 bits, exactly.
constexpr float FractionToUnitFloat(uint32_t x) {
  return static_cast<float>(x >> 8) * (1.0f / 16777216.0f);
}

// Point `index` of the Owen-scrambled Sobol sequence that `seed` names.
constexpr UnitPoint2 ScrambledSobol2D(uint64_t seed, uint32_t index) {
  const uint64_t h = Mix64(seed);
  const uint32_t shuffled = OwenScramble(index, static_cast<uint32_t>(h));
  const uint32_t su = static_cast<uint32_t>(h >> 32);
  const uint32_t sv = static_cast<uint32_t>(Mix64(h));
  return {FractionToUnitFloat(OwenScramble(SobolDimension0(shuffled), su)),
          FractionToUnitFloat(OwenScramble(SobolDimension1(shuffled), sv))};
}

}  // namespace rowtrace
