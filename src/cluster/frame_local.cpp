#include <cstring>
#include <memory>
#include <mutex>

#include "accel/parallel.h"
#include "cluster/cluster.h"
#include "cluster/frame_internal.h"
#include "core/error.h"
#include "core/progress.h"

namespace rowtrace {

void PrepareFrameResult(const Interpolator& bands, const RunOptions& options, uint8_t forms,
                        FrameResult* result) {
  result->pixels = FramePixels(bands.width(), bands.height(), bands.BandHeight());
  result->pixels.Allocate(forms);
  // The journal keeps how each pixel was made, so a resumed traced-pixel map is whole.
  if (options.TracksOrigins())
    result->origins.resize(static_cast<size_t>(bands.width()) * bands.height());
  if (options.profile_bands) {
    result->band_seconds.resize(bands.BandCount());
    result->band_bytes.resize(bands.BandCount());
  }
}

uint8_t KeptForm(const RunOptions& options) {
  return options.keep_form | (options.checkpoint.empty() ? 0 : kBandLinear);
}

std::unique_ptr<Journal> OpenCheckpoint(const Interpolator& bands, const RunOptions& options,
                                        FramePixels* pixels, std::vector<PixelOrigin>* origins,
                                        std::vector<int>* todo, int* resumed_rows) {
  todo->clear();
  *resumed_rows = 0;
  std::unique_ptr<Journal> journal;
  std::vector<bool> have(bands.height(), false);
  const int width = bands.width();
  if (options.checkpoint.empty()) {
  } else if (!options.resume) {
    journal = Journal::Create(options.checkpoint, options.settings, width, bands.height());
  } else {
    JournalContents contents;
    journal =
        Journal::Resume(options.checkpoint, options.settings, width, bands.height(), &contents);
    for (const JournalRow& row : contents.rows) {
      std::memcpy(pixels->LinearRow(row.row), row.colors.data(), sizeof(RGB) * width);
      if (!origins->empty())
        std::memcpy(origins->data() + static_cast<size_t>(row.row) * width, row.origins.data(),
                    width);
      if (!have[row.row]) ++*resumed_rows;
      have[row.row] = true;
    }
  }
  for (int band = 0; band < bands.BandCount(); ++band) {
    bool done = true;
    for (int y = bands.FirstRow(band); y < bands.FirstRow(band) + bands.RowsIn(band); ++y)
      done = done && have[y];
    if (!done)
      todo->push_back(band);
    else
      pixels->forms[band] |= kBandLinear;
  }
  return journal;
}

FrameResult RenderFrameLocal(const Interpolator& bands, const RunOptions& options, int threads) {
  const int width = bands.width();
  FrameResult result;
  const uint8_t keep = KeptForm(options);
  PrepareFrameResult(bands, options, keep, &result);
  const bool need_origins = options.TracksOrigins();
  std::vector<int> todo;
  std::unique_ptr<Journal> journal =
      OpenCheckpoint(bands, options, &result.pixels, &result.origins, &todo, &result.resumed_rows);
  std::mutex journal_mutex;

  // By default every CPU this process may run on (taskset, cgroups), and no more.
  if (threads <= 0) threads = AllowedCpus();
  std::unique_ptr<ThreadLimit> limit;
  if (threads > 0) limit = std::make_unique<ThreadLimit>(threads);
  const int used_threads = ThreadLimit::Active();

  Progress progress("render", bands.height(), options.progress);
  progress.Add(result.resumed_rows, 0);
  struct ThreadWork {
    BandStats stats;
    std::vector<RGB> pixels;
    std::vector<uint8_t> scratch;
    std::string message;
  };
  std::vector<ThreadWork> lanes(static_cast<size_t>(ThreadSlots()));
  const double start = WallSeconds();
  ParallelFor(0, static_cast<int>(todo.size()), 1, [&](int lo, int hi) {
    ThreadWork& lane = lanes[static_cast<size_t>(ThreadSlot())];
    BandStats& stats = lane.stats;
    for (int i = lo; i != hi; ++i) {
      const int band = todo[i];
      const double t0 = options.profile_bands ? WallSeconds() : 0;
      const int y0 = bands.FirstRow(band), rows = bands.RowsIn(band);
      const uint64_t rays_before = stats.rays.Total();
      PixelOrigin* origins =
          need_origins ? result.origins.data() + static_cast<size_t>(y0) * width : nullptr;
      RGB* px;
      if (keep & kBandLinear) {
        px = result.pixels.LinearRow(y0);
      } else {
        lane.pixels.resize(static_cast<size_t>(rows) * width);
        px = lane.pixels.data();
      }
      bands.RenderBand(band, px, origins, &stats);
      if (options.profile_bands) {
        // A band's cost is what a worker pays for it: rendering, and encoding for the wire.
        lane.message.clear();
        result.band_bytes[band] =
            AppendBand(&lane.message, options.wire, BandFacts{band, 0, 0, 0}, px,
                       options.keep_origins ? origins : nullptr, width, rows);
        result.band_seconds[band] = WallSeconds() - t0;
      }
      StoreBand(band, keep, px, &result.pixels, &lane.scratch);
      if (journal) {
        std::lock_guard<std::mutex> lock(journal_mutex);
        for (int k = 0; k < rows; ++k)
          journal->Append(y0 + k, px + static_cast<size_t>(k) * width,
                          origins + static_cast<size_t>(k) * width);
      }
      progress.Add(rows, stats.rays.Total() - rays_before);
    }
  });
  result.render_seconds = WallSeconds() - start;
  if (journal) journal->Sync();
  progress.Finish();
  for (const ThreadWork& lane : lanes) result.stats += lane.stats;
  if (!options.keep_origins) result.origins = {};

  RankStats rank;
  rank.host = HostName();
  rank.threads = used_threads;
  for (int band : todo) rank.rows += bands.RowsIn(band);
  rank.traced_pixels = result.stats.traced_pixels;
  rank.busy_seconds = result.render_seconds;
  rank.finish_seconds = result.render_seconds;
  result.per_rank.push_back(rank);
  return result;
}

}  // namespace rowtrace
