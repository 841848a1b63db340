// Running out of memory as an error, not as the kernel's kill.
#pragma once

#include <cstdint>

namespace rowtrace {

// The most memory this process could ever hold: the machine's RAM and swap, or its cgroup's
// limit where that is lower; 0 where neither can be read.
uint64_t MemoryCeilingBytes();

// Holds the process's data (heap and private mappings) to MemoryCeilingBytes, unless a
// lower limit is already set. An allocation past it then fails, and is reported as "out of
// memory" with exit 1, where Linux would have promised the memory and later killed the
// process (a 32768x32768 render with every output asked for needs about 31 GB).
void LimitDataToMemory();

}  // namespace rowtrace
