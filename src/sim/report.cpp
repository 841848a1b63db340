#include "sim/report.h"

#include <algorithm>
#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "core/numbers.h"

namespace rowtrace::sim {

nlohmann::ordered_json ToJson(const SimRun& run) {
  const Config& c = run.config;
  const Result& r = run.result;
  nlohmann::ordered_json j;
  j["schedule"] = ToString(c.schedule);
  j["workers"] = c.ranks;
  j["seconds"] = r.seconds;
  j["speedup"] = r.speedup;
  j["efficiency"] = r.efficiency;
  j["serial_seconds"] = r.serial_seconds;
  j["threads"] = c.threads;
  j["render_threads"] = r.render_threads;
  j["nodes"] = r.nodes;
  j["ranks_per_node"] = c.ranks_per_node;
  j["cores_per_node"] = c.cores_per_node;
  j["oversubscribed"] = r.oversubscribed;
  j["network"] = c.network.name;
  j["link_utilisation"] = r.link_utilisation;
  j["busy_seconds"] = r.busy_seconds;
  j["wait_seconds"] = r.wait_seconds;
  j["tail_seconds"] = r.tail_seconds;
  j["messages"] = r.messages;
  j["bytes"] = r.bytes;
  j["chunks"] = r.chunks;
  j["limit"] = r.limit;
  return j;
}

Scaling Summarise(const std::vector<SimRun>& runs) {
  Scaling s;
  if (runs.empty()) return s;
  s.schedule = ToString(runs.front().config.schedule);
  for (const SimRun& run : runs)
    if (run.result.speedup > s.peak_speedup) {
      s.peak_speedup = run.result.speedup;
      s.peak_workers = run.config.ranks;
      s.limit = run.result.limit;
    }
  for (const SimRun& run : runs)
    if (run.result.speedup >= 0.9 * s.peak_speedup) {
      s.near_peak_workers = run.config.ranks;
      break;
    }
  // Per render thread, so that the paper's idle rank 0 does not count as lost scaling.
  for (const SimRun& run : runs)
    if (run.result.speedup < 0.5 * run.result.render_threads) {
      s.half_efficiency_workers = run.config.ranks;
      s.limit = run.result.limit;
      break;
    }
  return s;
}

std::string Describe(const Scaling& s) {
  auto why = [](const std::string& limit) -> std::string {
    if (limit == "link") return "rank 0's link";
    if (limit == "granularity") return "band and chunk granularity";
    if (limit == "latency") return "waiting for chunks (round trips to rank 0)";
    if (limit == "imbalance") return "imbalance between ranks";
    if (limit == "master") return "rank 0 rendering nothing";
    if (limit == "none") return "nothing yet";
    return limit;
  };
  char line[400];
  if (s.half_efficiency_workers > 0)
    std::snprintf(line, sizeof line,
                  "%s: peak speedup %.1f at %d ranks (90 %% of it from %d); below 50 %% per render "
                  "thread from %d ranks, "
                  "bound by %s",
                  s.schedule.c_str(), s.peak_speedup, s.peak_workers, s.near_peak_workers,
                  s.half_efficiency_workers, why(s.limit).c_str());
  else
    std::snprintf(line, sizeof line,
                  "%s: peak speedup %.1f at %d ranks (90 %% of it from %d); 50 %% or more per "
                  "render thread throughout, "
                  "bound by %s at the peak",
                  s.schedule.c_str(), s.peak_speedup, s.peak_workers, s.near_peak_workers,
                  why(s.limit).c_str());
  return line;
}

std::vector<int> ParseWorkers(const std::string& text) {
  auto bad = [&]() {
    return UsageError("expected N, A-B or a list such as 1,2,4-8, not '" + text + "'");
  };
  auto number = [&](const std::string& part) {
    int v = 0;
    if (!ParseInt(part, &v)) throw bad();
    if (v < 1 || v > 4096)
      throw UsageError("rank counts must be from 1 to 4096, not " + Quoted(text));
    return v;
  };
  std::vector<int> out;
  std::istringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const size_t dash = item.find('-');
    if (dash == std::string::npos) {
      out.push_back(number(item));
    } else {
      const int a = number(item.substr(0, dash)), b = number(item.substr(dash + 1));
      if (b < a) throw bad();
      for (int v = a; v <= b; ++v) out.push_back(v);
    }
  }
  if (out.empty()) throw bad();
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

}  // namespace rowtrace::sim
