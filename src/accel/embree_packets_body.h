// The packet writers of embree_packets.h, included once per ISA by embree_packets_*.cpp;
// ROWTRACE_EMBREE_PACKETS names the table it defines.
#pragma once

#include <cstdint>
#include <cstring>

#include "accel/embree_packets.h"
#include "accel/ray_lanes_body.h"

#ifndef ROWTRACE_EMBREE_PACKETS
#error "define ROWTRACE_EMBREE_PACKETS before including embree_packets_body.h"
#endif

namespace rowtrace {
namespace {

// Each field is gathered in a register and stored whole: Embree's vector reads of it then
// take the store forwarded.
typedef uint32_t Uints __attribute__((vector_size(32)));

template <typename T>
void Store(const T& v, void* to) {
  std::memcpy(to, &v, sizeof v);
}

template <typename Packet>
void WriteRays(const Ray* rays, int count, int* valid, Packet* p) {
  Floats ox, oy, oz, dx, dy, dz, tnear, tfar;
  Floats* const field[8] = {&ox, &oy, &oz, &dx, &dy, &dz, &tnear, &tfar};
  RayFields(rays, count, field);
  // A ray whose origin or direction is not finite, or whose range is NaN, is left out:
  // Embree (built by Debian with assertions) aborts on it. It comes from a sample already
  // non-finite, which the renderer counts and blackens. (x - x is 0 only for finite x.)
  const auto finite = (ox - ox == 0) & (oy - oy == 0) & (oz - oz == 0) & (dx - dx == 0) &
                      (dy - dy == 0) & (dz - dz == 0) & (tnear == tnear) & (tfar == tfar);
  const Uints on = (Uints{0, 1, 2, 3, 4, 5, 6, 7} < static_cast<uint32_t>(count)) &
                   reinterpret_cast<const Uints&>(finite);
  Store(on, valid);
  Store(ox, p->org_x), Store(oy, p->org_y), Store(oz, p->org_z);
  Store(dx, p->dir_x), Store(dy, p->dir_y), Store(dz, p->dir_z);
  Store(tnear, p->tnear), Store(tfar, p->tfar);
  Store(Floats{}, p->time);
  Store(Uints{} - 1, p->mask);
  Store(Uints{0, 1, 2, 3, 4, 5, 6, 7}, p->id);
  Store(Uints{}, p->flags);
}

void RayHit8(const Ray* rays, int count, int* valid, RTCRayHit8* packet) {
  WriteRays(rays, count, valid, &packet->ray);
  Store(Uints{} + RTC_INVALID_GEOMETRY_ID, packet->hit.geomID);
  Store(Uints{} + RTC_INVALID_GEOMETRY_ID, packet->hit.instID[0]);
}

void Ray8(const Ray* rays, int count, int* valid, RTCRay8* packet) {
  WriteRays(rays, count, valid, packet);
}

}  // namespace

const EmbreePackets ROWTRACE_EMBREE_PACKETS = {RayHit8, Ray8};

}  // namespace rowtrace
