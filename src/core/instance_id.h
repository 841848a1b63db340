// Numbers that tell objects apart for the whole run, where an address could be reused:
// per-thread caches remember which renderer or interpolator they were filled for.
#pragma once

#include <atomic>
#include <cstdint>

namespace rowtrace {

// 1, 2, 3, ... across all callers; never 0, so 0 can mean "none yet".
inline uint64_t NextInstanceId() {
  static std::atomic<uint64_t> next{1};
  return next.fetch_add(1);
}

}  // namespace rowtrace
