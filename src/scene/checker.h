// Which checker cell a point lies in: Pigment::CellAt, and the renderer's per-ISA shading,
// which takes its own copy (an unnamed namespace, on purpose) so that the lookup is built
// for the renderer's ISA and inlined there.
#pragma once

#include <cmath>
#include <cstdint>

#include "scene/scene.h"

namespace rowtrace {
namespace {

struct CellIndex {
  long long x, y, z;
};
inline CellIndex CheckerCell(const Vec3f& pos, float cell) {
  // A small bias keeps surfaces lying exactly on a cell boundary (a floor at y = 0) on one
  // side of it despite rounding in the hit point.
  constexpr float kBias = 1e-4f;
  const float inv = 1.0f / cell;
  return {static_cast<long long>(std::floor(pos.x * inv + kBias)),
          static_cast<long long>(std::floor(pos.y * inv + kBias)),
          static_cast<long long>(std::floor(pos.z * inv + kBias))};
}

// Pigment::CellAt; `key` (may be null) as it says.
inline int CheckerCellAt(const Pigment& p, const Vec3f& pos, uint64_t* key) {
  if (!p.checker_other) {
    if (key) *key = 0;
    return 0;
  }
  const CellIndex c = CheckerCell(pos, p.cell);
  if (key) {
    const auto h = [](long long v) { return static_cast<uint64_t>(v) * 0x9e3779b97f4a7c15ULL; };
    *key = h(c.x) ^ (h(c.y) << 21 | h(c.y) >> 43) ^ (h(c.z) << 42 | h(c.z) >> 22);
  }
  return static_cast<int>((c.x + c.y + c.z) & 1);
}

}  // namespace
}  // namespace rowtrace
