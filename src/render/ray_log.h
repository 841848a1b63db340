// Every packet of rays a render sends to the intersector, in order, for replaying the same
// queries through Embree alone (bench/embree_replay_bench.cpp). Recording is for one thread
// only, and built only with ROWTRACE_RAY_LOG.
#pragma once

#include <cstdint>
#include <vector>

#include "core/ray.h"

namespace rowtrace {

struct RayLog {
  enum Kind : uint8_t { kClosest, kShadow };
  struct Packet {
    Kind kind;
    uint8_t count;
    uint32_t first;  // index into rays
  };
  std::vector<Ray> rays;
  std::vector<Packet> packets;
  void Add(Kind kind, const Ray* r, int n) {
    packets.push_back({kind, static_cast<uint8_t>(n), static_cast<uint32_t>(rays.size())});
    rays.insert(rays.end(), r, r + n);
  }
};

}  // namespace rowtrace
