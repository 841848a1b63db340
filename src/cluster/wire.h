// The messages ranks exchange, as bytes. Fields are written in the host's byte order:
// a job's ranks must share one (every MPI cluster rowtrace targets is little-endian x86
// or ARM). Colours travel as the renderer's float bits, so no rounding can creep in.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/color.h"
#include "interp/interpolator.h"

namespace rowtrace {

enum WireTag : int {
  kTagJob = 1,        // root -> worker: JobBlock (paper schedule)
  kTagRequest = 2,    // worker -> root: wants a chunk (dynamic schedule); no payload
  kTagChunk = 3,      // root -> worker: Span of positions; empty means no more work
  kTagBands = 4,      // worker -> root: finished bands (band_wire.h)
  kTagDone = 5,       // worker -> root: RankReport, after its last row
  kTagFailed = 6,     // worker -> root: why it cannot go on, as text
  kTagHeartbeat = 7,  // worker -> root: alive; no payload
  kTagFinish = 10,    // root -> worker: every row is in; the job ends; no payload
  kTagGoodbye = 11,   // worker -> root: leaving, after kTagFinish; no payload
  kTagRelease = 12,   // root -> worker: no rank froze; finalize; no payload
  // A sequence (frame_sequence.cpp):
  kTagFrameChunk = 8,  // root -> worker: FrameSpan; an empty span means no more work
  kTagFrameBands = 9,  // worker -> root: a frame's index, then its finished bands
};

// The paper's SendingBlock: the positions a worker renders, and what the pixels depend
// on (size, antialiasing, step, threshold, scene), so that a worker started with other
// settings refuses the job instead of rendering a different image.
struct JobBlock {
  int32_t begin = 0, end = 0;  // positions in the list of bands to render
  int32_t first_row = 0, last_row = 0;
  int32_t width = 0, height = 0;
  uint64_t scene_hash = 0;
  std::string settings;  // the settings line (aa, step, koef, ...), as in the journal
};
std::string EncodeJobBlock(const JobBlock& job);
JobBlock DecodeJobBlock(const std::string& bytes);  // throws RuntimeFailure when malformed

std::string EncodeSpan(int begin, int end);
void DecodeSpan(const std::string& bytes, int* begin, int* end);

// Bands [begin, end) of the sequence's frame `frame` (its index in the sequence).
std::string EncodeFrameSpan(int frame, int begin, int end);
void DecodeFrameSpan(const std::string& bytes, int* frame, int* begin, int* end);

// A band message of a sequence: the frame's index before the bands (band_wire.h).
std::string FrameBandsHeader(int frame);
// Splits a kTagFrameBands message into its frame index and its bands; throws
// RuntimeFailure when it is too short.
std::string SplitFrameBands(const std::string& bytes, int* frame);

// What a worker tells the root when it is done.
struct RankReport {
  int64_t rows = 0;
  BandStats stats;
  double busy_seconds = 0;  // per thread, averaged
  uint64_t messages = 0;    // sent by this rank
  uint64_t bytes_sent = 0;
};
std::string EncodeReport(const RankReport& report);
RankReport DecodeReport(const std::string& bytes);

}  // namespace rowtrace
