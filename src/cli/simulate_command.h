// `rowtrace simulate`: predicts render time and speedup for many ranks from a measured
// per-band profile, a network model and a node layout (sim/sim.h).
#pragma once

#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace rowtrace {

struct SimulateOptions {
  std::string profile;               // CSV from `rowtrace render --profile`
  std::optional<int> width;          // row width in pixels; unset takes the profile's
  std::string network = "1gbe";      // preset
  std::optional<double> latency_us;  // overrides of the preset
  std::optional<double> bandwidth_mbs;
  std::optional<double> message_us;
  std::string workers = "1-186";
  int cores_per_node = 2;
  std::optional<int> ranks_per_node;  // unset: one rank per core
  std::optional<int> threads;         // per rank; unset: the node's cores shared by its ranks
  std::string schedule = "all";
  std::optional<double> cost_scale;      // unset: 1, or what --serial-seconds implies
  std::optional<double> serial_seconds;  // scale the profile to this serial time (another CPU)
  std::optional<double> poll_us;         // unset: as the MPI code's loops look
  bool origins = false;
  bool raw_bands = false;  // bands at 12 bytes a pixel, not the profile's bytes
  bool json = false;
  std::string plot;  // PNG of speedup against ranks
};

void AddSimulateOptions(CLI::App& app, SimulateOptions& options);
int RunSimulate(const SimulateOptions& options);

}  // namespace rowtrace
