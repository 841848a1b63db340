// How bands are shared out under each schedule. Pure arithmetic on counts, so that it can
// be tested without MPI; positions index the list of bands still to render.
#pragma once

#include <cstdint>
#include <string>

namespace rowtrace {

enum class Schedule { kPaper, kInterleaved, kDynamic };
std::string ToString(Schedule schedule);
// "paper", "interleaved" or "dynamic"; throws UsageError otherwise.
Schedule ParseSchedule(const std::string& name);

struct Span {
  int begin = 0;  // first position
  int end = 0;    // one past the last
  int size() const { return end - begin; }
  bool empty() const { return end <= begin; }
};

// The paper's split: `count` positions in `workers` contiguous blocks whose sizes differ
// by at most one, the larger ones first. Block `index` is 0-based.
Span PaperBlock(int index, int workers, int count);

// Tachyon's split: position i belongs to rank i mod ranks.
inline bool InterleavedOwns(int position, int rank, int ranks) { return position % ranks == rank; }

// Guided self-scheduling with request-ahead. Rank 0 sends every worker its first chunk
// unasked, so no worker starts by waiting for a round trip. A rank with `threads` threads asking
// when `remaining` bands are unassigned and the job has `total_threads` threads gets a third of its
// fair share of what is left, never less than one band per thread nor more than is left. Chunks
// shrink geometrically, so the last ones are small enough to even out the finish. Why a third, not
// a half or a quarter: docs/bench/decisions.md.
int DynamicChunk(int remaining, int threads, int total_threads);

// A rank asks for its next chunk once this few bands are left unstarted in its queue:
// one per thread, so every thread still has work while the request travels.
inline int RequestAheadThreshold(int threads) { return threads; }

// How often an idle main loop looks for MPI messages, in microseconds. A finished band
// wakes the loop at once; messages from other ranks are found by looking. Rank 0 looks
// more often the more workers may be waiting for its answer; a worker looks often only
// while it waits for a chunk, and rank 0 under the paper schedule, which renders nothing,
// always does.
constexpr int kWorkerIdlePollUs = 1000;
constexpr int kWorkerWaitingPollUs = 50;
constexpr int kGatherOnlyPollUs = 100;
inline int RootPollUs(int workers) {
  const int us = 1000 / (workers > 0 ? workers : 1);
  return us < 50 ? 50 : us;
}

}  // namespace rowtrace
