// What the renderer's baseline and per-ISA files share. In an unnamed namespace, on
// purpose: each file gets its own copy, built for its ISA, that no other file can pick up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>

#include "core/hash_rng.h"

namespace rowtrace {
namespace {

// An array left uninitialised. Rays, hits and colours zero themselves when constructed,
// and a batch's arrays (some 16 KB per shading call) were being cleared on every call;
// every element is written before it is read.
template <typename T, int N>
class BatchArray {
 public:
  operator T*() { return std::launder(reinterpret_cast<T*>(storage_)); }

 private:
  alignas(T) std::byte storage_[sizeof(T) * N];
};

}  // namespace
}  // namespace rowtrace
