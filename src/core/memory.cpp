#include "core/memory.h"

#include <sys/mman.h>
#include <sys/resource.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/numbers.h"

namespace rowtrace {
namespace {

// The number a cgroup file holds; nullopt-like false for "max", a missing file or garbage.
bool ReadNumber(const std::string& path, uint64_t* out) {
  std::ifstream in(path);
  std::string text;
  return static_cast<bool>(in >> text) && ParseUint(text, out);
}

// A /proc file's "Key:   123 kB" line, in bytes.
bool ReadKilobytes(const std::string& path, const std::string& key, uint64_t* out) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size() + 1, key + ":") != 0) continue;
    std::istringstream fields(line.substr(key.size() + 1));
    std::string number;
    uint64_t kb = 0;
    if (!(fields >> number) || !ParseUint(number, &kb)) return false;
    *out = kb * 1024;
    return true;
  }
  return false;
}

void Consider(MemoryRoom* room, uint64_t bytes, const std::string& limit) {
  if (bytes < room->bytes) *room = MemoryRoom{bytes, limit};
}

// Limit minus use of the cgroup `dir` (a path under the hierarchy mounted at `mount`) and of
// each cgroup above it, by the hierarchy's files: v2's memory.max and memory.current, v1's
// memory.limit_in_bytes and memory.usage_in_bytes. Inside a container the path may lie
// outside what is mounted, whose root is then the container's own cgroup.
void ConsiderCgroups(MemoryRoom* room, const std::string& mount, std::string dir,
                     const char* limit_file, const char* usage_file) {
  if (dir == "/" || !std::filesystem::is_directory(mount + dir)) dir.clear();
  for (;;) {
    uint64_t limit = 0, usage = 0;
    // v1 writes "no limit" as 2^63 rounded down to a page.
    if (ReadNumber(mount + dir + "/" + limit_file, &limit) &&
        ReadNumber(mount + dir + "/" + usage_file, &usage) && limit < (uint64_t{1} << 62))
      Consider(room, limit > usage ? limit - usage : 0,
               std::string("the cgroup's ") + limit_file + " (" + (dir.empty() ? "/" : dir) + ")");
    if (dir.empty()) return;
    dir.resize(dir.find_last_of('/'));
  }
}

}  // namespace

MemoryRoom AvailableMemory() {
  MemoryRoom room;
  uint64_t available = 0, swap = 0;
  if (ReadKilobytes("/proc/meminfo", "MemAvailable", &available)) {
    ReadKilobytes("/proc/meminfo", "SwapFree", &swap);
    Consider(&room, available + swap, "the machine's free memory (MemAvailable and free swap)");
  }
  // /proc/self/cgroup: "0::/path" for the unified (v2) hierarchy, "N:memory:/path" for v1.
  std::ifstream groups("/proc/self/cgroup");
  std::string line;
  while (std::getline(groups, line)) {
    const size_t a = line.find(':'), b = line.find(':', a + 1);
    if (a == std::string::npos || b == std::string::npos) continue;
    // Appended, not concatenated: GCC 12 -Wrestrict misreads "," + substr.
    std::string controllers(1, ',');
    controllers.append(line, a + 1, b - a - 1);
    controllers.push_back(',');
    const std::string path = line.substr(b + 1);
    if (controllers == ",,")
      ConsiderCgroups(&room, "/sys/fs/cgroup", path, "memory.max", "memory.current");
    else if (controllers.find(",memory,") != std::string::npos)
      ConsiderCgroups(&room, "/sys/fs/cgroup/memory", path, "memory.limit_in_bytes",
                      "memory.usage_in_bytes");
  }
  rlimit as{};
  uint64_t size = 0;
  if (getrlimit(RLIMIT_AS, &as) == 0 && as.rlim_cur != RLIM_INFINITY &&
      ReadKilobytes("/proc/self/status", "VmSize", &size))
    Consider(&room, as.rlim_cur > size ? as.rlim_cur - size : 0,
             "the address-space limit (RLIMIT_AS, ulimit -v)");
  return room;
}

std::string FormatBytes(double bytes) {
  char text[32];
  if (bytes >= 1e9)
    std::snprintf(text, sizeof text, "%.3g GB", bytes / 1e9);
  else if (bytes >= 1e6)
    std::snprintf(text, sizeof text, "%.3g MB", bytes / 1e6);
  else
    std::snprintf(text, sizeof text, "%.3g kB", bytes / 1e3);
  return text;
}

void AdviseHugePages(void* data, size_t bytes) {
#ifdef MADV_HUGEPAGE
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  if (bytes < 4 * kHuge) return;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

}  // namespace rowtrace
