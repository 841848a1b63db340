#include "core/memory_limit.h"

#include <sys/resource.h>
#include <sys/sysinfo.h>

#include <algorithm>
#include <fstream>
#include <string>

namespace rowtrace {

namespace {

// A cgroup v2 limit file's value; 0 for "max", a missing file, or anything else.
uint64_t CgroupLimit(const char* path) {
  std::ifstream in(path);
  std::string text;
  if (!(in >> text) || text == "max") return 0;
  try {
    return std::stoull(text);
  } catch (...) {
    return 0;
  }
}

}  // namespace

uint64_t MemoryCeilingBytes() {
  struct sysinfo si {};
  uint64_t machine = 0;
  if (sysinfo(&si) == 0)
    machine = (static_cast<uint64_t>(si.totalram) + si.totalswap) * si.mem_unit;
  const uint64_t group = CgroupLimit("/sys/fs/cgroup/memory.max");
  if (group == 0) return machine;
  const uint64_t group_swap = CgroupLimit("/sys/fs/cgroup/memory.swap.max");
  const uint64_t ceiling = group + group_swap;
  return machine == 0 ? ceiling : std::min(machine, ceiling);
}

void LimitDataToMemory() {
  const uint64_t ceiling = MemoryCeilingBytes();
  rlimit limit{};
  if (ceiling == 0 || getrlimit(RLIMIT_DATA, &limit) != 0) return;
  if (limit.rlim_cur != RLIM_INFINITY && limit.rlim_cur <= ceiling) return;
  limit.rlim_cur = static_cast<rlim_t>(ceiling);
  if (limit.rlim_max != RLIM_INFINITY) limit.rlim_cur = std::min(limit.rlim_cur, limit.rlim_max);
  setrlimit(RLIMIT_DATA, &limit);
}

}  // namespace rowtrace
