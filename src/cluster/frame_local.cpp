#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <cstring>
#include <memory>

#include "cluster/frame.h"
#include "core/progress.h"

namespace rowtrace {

std::string ToString(Schedule schedule) {
  switch (schedule) {
    case Schedule::kPaper: return "paper";
    case Schedule::kInterleaved: return "interleaved";
    case Schedule::kDynamic: return "dynamic";
  }
  return "?";
}

FrameResult RenderFrameLocal(const BandRenderer& bands, const RunOptions& options, int threads) {
  const int width = bands.width();
  FrameResult result;
  result.image = Image(width, bands.height());
  if (options.keep_origins) result.origins.resize(static_cast<size_t>(width) * bands.height());
  if (options.profile_bands) result.band_seconds.resize(bands.BandCount());

  std::unique_ptr<tbb::global_control> limit;
  if (threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, threads);
  const int used_threads = static_cast<int>(
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));

  Progress progress("render", bands.height(), options.progress);
  tbb::enumerable_thread_specific<BandStats> per_thread;
  const double start = WallSeconds();
  tbb::parallel_for(tbb::blocked_range<int>(0, bands.BandCount(), 1), [&](const tbb::blocked_range<int>& r) {
    BandStats& stats = per_thread.local();
    for (int band = r.begin(); band != r.end(); ++band) {
      const double t0 = options.profile_bands ? WallSeconds() : 0;
      const int y0 = bands.FirstRow(band);
      const uint64_t rays_before = stats.rays.Total();
      bands.RenderBand(band, result.image.row(y0),
                       options.keep_origins ? result.origins.data() + static_cast<size_t>(y0) * width : nullptr,
                       &stats);
      if (options.profile_bands) result.band_seconds[band] = WallSeconds() - t0;
      progress.Add(bands.RowsIn(band), stats.rays.Total() - rays_before);
    }
  });
  result.render_seconds = WallSeconds() - start;
  progress.Finish();
  for (const BandStats& s : per_thread) result.stats += s;

  RankStats rank;
  char host[256] = "localhost";
  ::gethostname(host, sizeof host - 1);
  rank.host = host;
  rank.threads = used_threads;
  rank.rows = bands.height();
  rank.traced_pixels = result.stats.traced_pixels;
  rank.busy_seconds = result.render_seconds;
  rank.finish_seconds = result.render_seconds;
  result.per_rank.push_back(rank);
  return result;
}

}  // namespace rowtrace
