#include "core/build_id.h"

#include <cstdio>
#include <fstream>
#include <vector>

#include "core/fnv1a.h"

namespace rowtrace {

const std::string& BuildId() {
  static const std::string id = [] {
    std::ifstream in("/proc/self/exe", std::ios::binary);
    if (!in) return std::string("unknown");
    uint64_t h = kFnv1aStart;
    std::vector<char> block(1 << 16);
    while (in.read(block.data(), static_cast<std::streamsize>(block.size())) || in.gcount() > 0)
      h = Fnv1a(block.data(), static_cast<size_t>(in.gcount()), h);
    char hex[17];
    std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
    return std::string(hex);
  }();
  return id;
}

}  // namespace rowtrace
