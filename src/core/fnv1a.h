// FNV-1a, 64 bits: the checksum of journal records, the scene hash, and the hashes that
// ranks compare to learn whether they agree.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace rowtrace {

constexpr uint64_t kFnv1aStart = 1469598103934665603ull;

// Continues the hash `h` over `n` bytes: Fnv1a(b, Fnv1a(a)) hashes a then b.
inline uint64_t Fnv1a(const void* data, size_t n, uint64_t h = kFnv1aStart) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

inline uint64_t Fnv1a(std::string_view text, uint64_t h = kFnv1aStart) {
  return Fnv1a(text.data(), text.size(), h);
}

}  // namespace rowtrace
