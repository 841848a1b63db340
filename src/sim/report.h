// What `rowtrace simulate` prints: one record per schedule and rank count, and where each
// schedule stops scaling.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/sim.h"

namespace rowtrace::sim {

struct SimRun {
  Config config;
  Result result;
};

// schedule, workers (ranks, rank 0 included), seconds, speedup, efficiency, then the
// layout, the network and what bounds the run.
nlohmann::ordered_json ToJson(const SimRun& run);

// Where one schedule's curve flattens, over runs of one schedule in rising rank count.
struct Scaling {
  std::string schedule;
  double peak_speedup = 0;
  int peak_workers = 0;
  int near_peak_workers = 0;        // fewest ranks reaching 90 % of the peak speedup
  int half_efficiency_workers = 0;  // fewest ranks below 50 % speedup per render thread; 0 if none
  std::string limit;  // Limit() where efficiency first falls below 50 %, else at the peak
};
Scaling Summarise(const std::vector<SimRun>& runs);

// "dynamic: peak speedup 61.2 at 120 ranks (90 % of it from 80); efficiency below 50 %
// from 96 ranks, bound by rank 0's link"
std::string Describe(const Scaling& s);

// Parses "N", "A-B" or "A,B,C-D" into rising rank counts from 1 to 4096.
std::vector<int> ParseWorkers(const std::string& text);

}  // namespace rowtrace::sim
