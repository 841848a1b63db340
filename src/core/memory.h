// How much more memory this process may take before something refuses it: the machine (its
// free RAM and swap), the cgroup it runs in (Slurm's --mem is a cgroup's limit), or its
// address-space limit (ulimit -v). Linux grants more than it has and kills the process when
// the memory is touched, so a render that cannot fit must be refused before it starts.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace rowtrace {

struct MemoryRoom {
  uint64_t bytes = UINT64_MAX;  // UINT64_MAX: no limit could be read
  std::string limit;            // what sets it, for messages: "the machine's free memory", ...
};

MemoryRoom AvailableMemory();

// "27.3 GB", "512 MB": decimal units, three significant digits.
std::string FormatBytes(double bytes);

// Asks the kernel for huge pages under [data, data + bytes), before it is first touched:
// fresh memory costs a page fault per 4 KiB page, which on some virtual machines takes
// longer than filling it (0.3 s of reading a 140 MB file's 0.45 s). Nothing where the
// kernel gives them only on request and refuses, or the range is small.
void AdviseHugePages(void* data, size_t bytes);

}  // namespace rowtrace
