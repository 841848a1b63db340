// `rowtrace simulate`: predicts render time and speedup for many ranks from a measured
// per-band profile, a network model and a node layout (sim/sim.h).
#pragma once

#include <string>

namespace CLI {
class App;
}

namespace rowtrace {

struct SimulateOptions {
  std::string profile;           // CSV from `rowtrace render --profile`
  int width = 0;                 // row width in pixels; 0 takes the profile's
  std::string network = "1gbe";  // preset
  double latency_us = -1;        // overrides of the preset; negative keeps it
  double bandwidth_mbs = -1;
  double message_us = -1;
  std::string workers = "1-186";
  int cores_per_node = 2;
  int ranks_per_node = 0;  // 0: one rank per core
  int threads = 0;         // per rank; 0: the node's cores shared by its ranks
  std::string schedule = "all";
  double cost_scale = 0;       // 0: 1, or what --serial-seconds implies
  double serial_seconds = 0;   // scale the profile to this serial time (another CPU)
  double poll_us = 500;
  bool origins = false;
  bool json = false;
  std::string plot;  // PNG of speedup against ranks
};

void AddSimulateOptions(CLI::App& app, SimulateOptions& options);
int RunSimulate(const SimulateOptions& options);

}  // namespace rowtrace
