// Rays into Embree's 8-wide packets, built once per ISA (embree_packets_*.cpp). Embree reads
// a packet's fields as whole vectors: written lane by lane in baseline code, each such read
// waits for the stores to retire instead of taking them forwarded (a fifth of teapot-3's
// render time on an AVX-512 CPU, docs/bench/isa.md).
#pragma once

#include <embree3/rtcore.h>

#include "accel/isa.h"
#include "core/ray.h"

namespace rowtrace {

struct EmbreePackets {
  // Rays [0, count) into the packet, lanes past `count` repeating ray 0, switched off in
  // `valid`; hits cleared.
  void (*ray_hit8)(const Ray* rays, int count, int* valid, RTCRayHit8* packet);
  void (*ray8)(const Ray* rays, int count, int* valid, RTCRay8* packet);
};
extern const EmbreePackets kEmbreePacketsSse42, kEmbreePacketsAvx2, kEmbreePacketsAvx512;
const EmbreePackets& EmbreePacketsFor(Isa isa);

}  // namespace rowtrace
