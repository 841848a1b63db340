#include <algorithm>

#include "core/error.h"
#include "sim/sim.h"

namespace rowtrace::sim {
namespace {

// Typical MPI ping-pong figures (one-way latency of a small message, streaming bandwidth
// of large ones) for each kind of link; the per-message cost is the MPI stack's time per
// message at either end. `local` is this machine's shared memory: a 21.6 KB row (1800 RGB
// floats and the header) crosses in 5.3 us.
// Eager limits are Open MPI's defaults: vader (shared memory) 4 KB, tcp 64 KB; UCX on
// InfiniBand switches to rendezvous near 8 KB.
const Network kPresets[] = {
    {"local", 0.5e-6, 4.8e9, 0.3e-6, 4096},
    {"1gbe", 50e-6, 112e6, 2e-6, 65536},  // Gigabit Ethernet over TCP, as on NeClus
    {"10gbe", 12e-6, 1.1e9, 1e-6, 65536},
    {"ib100", 1.2e-6, 12e9, 0.3e-6, 8192},  // 100 Gb/s InfiniBand (EDR)
};

}  // namespace

Network NetworkPreset(const std::string& name) {
  for (const Network& n : kPresets)
    if (n.name == name) return n;
  std::string names;
  for (const std::string& n : NetworkPresetNames()) names += (names.empty() ? "" : ", ") + n;
  throw UsageError("--network: expected one of " + names + ", not '" + name + "'");
}

std::vector<std::string> NetworkPresetNames() {
  std::vector<std::string> names;
  for (const Network& n : kPresets) names.push_back(n.name);
  return names;
}


}  // namespace rowtrace::sim
