#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "core/error.h"
#include "sim/sim.h"

namespace rowtrace::sim {
namespace {

// Typical MPI ping-pong figures (one-way latency of a small message, streaming bandwidth
// of large ones) for each kind of link; the per-message cost is the MPI stack's time per
// message at either end. `local` is this machine's shared memory (docs/bench/decisions.md).
// Eager limits are Open MPI's defaults: vader (shared memory) 4 KB, tcp 64 KB; UCX on
// InfiniBand switches to rendezvous near 8 KB.
const Network kPresets[] = {
    {"local", 0.5e-6, 4.8e9, 0.3e-6, 4096},
    {"1gbe", 50e-6, 112e6, 2e-6, 65536},  // Gigabit Ethernet over TCP, as on NeClus
    {"10gbe", 12e-6, 1.1e9, 1e-6, 65536},
    {"ib100", 1.2e-6, 12e9, 0.3e-6, 8192},  // 100 Gb/s InfiniBand (EDR)
};

// "100mbit" -> 12.5e6 bytes/s; "200us" -> 200e-6 s. Returns false on anything else.
bool ParseQuantity(const std::string& text,
                   const std::vector<std::pair<std::string, double>>& units, double* out) {
  size_t used = 0;
  double value = 0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    return false;
  }
  const std::string unit = text.substr(used);
  for (const auto& [name, scale] : units)
    if (unit == name && value > 0 && std::isfinite(value)) {
      *out = value * scale;
      return true;
    }
  return false;
}

}  // namespace

Network NetworkPreset(const std::string& name) {
  for (const Network& n : kPresets)
    if (n.name == name) return n;
  const size_t comma = name.find(',');
  const std::string bandwidth = name.substr(0, comma);
  const std::string latency = comma == std::string::npos ? "50us" : name.substr(comma + 1);
  Network link = NetworkPreset("1gbe");
  link.name = name;
  if (!ParseQuantity(bandwidth,
                     {{"bit", 1 / 8.0}, {"kbit", 1e3 / 8}, {"mbit", 1e6 / 8}, {"gbit", 1e9 / 8}},
                     &link.bandwidth) ||
      !ParseQuantity(latency, {{"us", 1e-6}, {"ms", 1e-3}, {"s", 1}}, &link.latency)) {
    std::string names;
    for (const std::string& n : NetworkPresetNames()) names += (names.empty() ? "" : ", ") + n;
    throw UsageError("expected one of " + names +
                     ", or BANDWIDTH[,LATENCY] such as 100mbit,200us, not '" + name + "'");
  }
  return link;
}

std::vector<std::string> NetworkPresetNames() {
  std::vector<std::string> names;
  for (const Network& n : kPresets) names.push_back(n.name);
  return names;
}

}  // namespace rowtrace::sim
