#include "cluster/schedule.h"

#include <algorithm>

#include "core/error.h"

namespace rowtrace {

std::string ToString(Schedule schedule) {
  switch (schedule) {
    case Schedule::kPaper:
      return "paper";
    case Schedule::kInterleaved:
      return "interleaved";
    case Schedule::kDynamic:
      return "dynamic";
  }
  return "?";
}

Schedule ParseSchedule(const std::string& name) {
  if (name == "paper") return Schedule::kPaper;
  if (name == "interleaved") return Schedule::kInterleaved;
  if (name == "dynamic") return Schedule::kDynamic;
  throw UsageError("expected paper, interleaved or dynamic, not '" + name + "'");
}

Span PaperBlock(int index, int workers, int count) {
  const int base = count / workers;
  const int extra = count % workers;
  Span s;
  s.begin = index * base + std::min(index, extra);
  s.end = s.begin + base + (index < extra ? 1 : 0);
  return s;
}

int DynamicChunk(int remaining, int threads, int total_threads) {
  if (remaining <= 0) return 0;
  threads = std::max(threads, 1);
  total_threads = std::max(total_threads, threads);
  const int64_t share =
      (static_cast<int64_t>(remaining) * threads + total_threads - 1) / total_threads;
  const int64_t chunk = std::max<int64_t>((share + 2) / 3, threads);
  return static_cast<int>(std::min<int64_t>(chunk, remaining));
}

}  // namespace rowtrace
