// How bands are shared out under each schedule. Pure arithmetic on counts, so that it can
// be tested without MPI; positions index the list of bands still to render.
#pragma once

#include <cstdint>
#include <string>

namespace rowtrace {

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

// Guided self-scheduling with request-ahead. A rank with `threads` threads asking when
// `remaining` bands are unassigned and the job has `total_threads` threads gets half its
// fair share of what is left, never less than one band per thread nor more than is left.
// Chunks shrink geometrically, so the last ones are small enough to even out the finish.
int DynamicChunk(int remaining, int threads, int total_threads);

// A rank asks for its next chunk once this few bands are left unstarted in its queue:
// one per thread, so every thread still has work while the request travels.
inline int RequestAheadThreshold(int threads) { return threads; }

}  // namespace rowtrace
