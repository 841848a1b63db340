// Renders a whole frame: in this process with threads, or across the ranks of an MPI job
// under a schedule. Rendering itself never learns how the image was split.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cluster/band_wire.h"
#include "cluster/schedule.h"
#include "core/frame_pixels.h"
#include "interp/interpolator.h"

namespace rowtrace {

struct RunOptions {
  Schedule schedule = Schedule::kDynamic;
  int threads = 0;         // per rank; 0 picks the host's cores divided by its ranks
  bool progress = true;    // false with --quiet
  std::string checkpoint;  // journal of finished rows, empty for none
  bool resume = false;
  bool keep_origins = false;   // gather the traced-pixel map
  bool profile_bands = false;  // record each band's render time and wire bytes
  // BandForm bits in which the root keeps the bands rendered in its own process (none:
  // nothing is kept, as for a render without an image); a journal needs kBandLinear.
  uint8_t keep_form = kBandLinear;
  // How workers send their bands; the root keeps each in the form its wire delivers.
  Wire wire = Wire::kFloat;
  // What every pixel depends on (scene hash, size, aa, depth, seed, interpolation), one
  // line: the journal's header and the paper's job block carry it, and ranks compare it.
  std::string settings;
  uint64_t scene_hash = 0;

  // Whether each pixel's origin (traced or interpolated) is needed: for the map, or for
  // the journal, which records it.
  bool TracksOrigins() const { return keep_origins || !checkpoint.empty(); }
};

struct RankStats {
  int rank = 0;
  std::string host;
  int threads = 1;
  int64_t rows = 0;
  uint64_t traced_pixels = 0;
  double busy_seconds = 0;
  double idle_seconds = 0;
  double finish_seconds = 0;  // since the render started
};

struct FrameResult {
  bool is_root = true;  // only the root holds the image
  FramePixels pixels;
  std::vector<PixelOrigin> origins;  // when RunOptions::keep_origins
  std::vector<double> band_seconds;  // when RunOptions::profile_bands
  std::vector<uint64_t> band_bytes;  // the same: each band's bytes in a band message
  BandStats stats;                   // summed over all ranks
  double render_seconds = 0;
  int ranks = 1;
  Schedule schedule = Schedule::kDynamic;
  uint64_t messages = 0;
  uint64_t bytes_sent = 0;
  std::vector<RankStats> per_rank;
  double startup_seconds = 0;  // MPI_Init and the set-up exchanges, before the render
  int resumed_rows = 0;        // rows taken from the journal by --resume
  uint64_t rays = 0;           // in a sequence: every ray of the frame's bands
  // On a rank other than the root: the exit code when the job stopped before rendering
  // (the root has thrown the error and prints it).
  int exit_code = 0;
};

class Cluster;

// Renders all bands in this process with `threads` TBB threads (0 = all cores).
// With RunOptions::checkpoint, journals finished rows and, with resume, renders only the
// missing ones.
FrameResult RenderFrameLocal(const Interpolator& bands, const RunOptions& options, int threads);

// Renders the frame across the ranks of `cluster` under options.schedule; in this process
// alone when the cluster is not distributed. Collective: every rank calls it.
FrameResult RenderFrame(const Interpolator& bands, const RunOptions& options, Cluster& cluster);

// One frame of a sequence as a rank builds it: its bands, and what they point into.
struct SequenceFrame {
  std::shared_ptr<const void> owner;  // keeps the frame's scene and renderer alive
  const Interpolator* bands = nullptr;
  RunOptions run;            // the frame's own settings line, scene hash and resume
  double built_at = 0;       // WallSeconds when its building began
  double build_seconds = 0;  // its acceleration structure
};
// Builds the frame at `index` in the sequence (0 for the first frame rendered).
using FrameProvider = std::function<SequenceFrame(int index)>;
// Takes a finished frame on the root, in the sequence's order.
using FrameSink = std::function<void(int index, const SequenceFrame& frame, FrameResult&& result)>;

// Frames handed out and not yet complete on the root, at most: the one being finished and
// the next two. It bounds the frames every rank holds and the root's unfinished pixels.
constexpr int kLiveFrames = 3;

// Whether RenderSequence carries ranks from frame to frame under these options; if not,
// the caller renders frame by frame with RenderFrame.
bool CarriesFrames(const RunOptions& options, const Cluster& cluster);

// Renders frames 0 .. count-1 across the ranks of `cluster` as one stream of (frame,
// band) units under the dynamic schedule, with no barrier between frames: a rank goes on
// to the next frame's bands while the last ones of a frame are in flight. Each rank keeps
// a few frames live, building each (`frame_at`) when it first gets one of its bands; the
// root hands `sink` each frame as soon as its last row arrives. A frame's render_seconds
// run from the hand-out of its first band to the arrival of its last row, so the frames'
// times overlap. `options` carries the job's settings (the first frame's), which every rank
// must share. Collective. Returns 0, or on a rank other than the root the exit code when
// the job stopped before rendering. Needs CarriesFrames.
int RenderSequence(int count, const FrameProvider& frame_at, const FrameSink& sink,
                   const RunOptions& options, Cluster& cluster);

}  // namespace rowtrace
