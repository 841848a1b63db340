// Renders a whole frame: in this process with threads, or across the ranks of an MPI job
// under a schedule. Rendering itself never learns how the image was split.
#pragma once

#include <cstdint>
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

}  // namespace rowtrace
