#include "cluster/render_lanes.h"

#include "core/error.h"
#include "core/progress.h"

namespace rowtrace {

void RenderLanes::RunLane(int lane) {
  FloatModeGuard float_mode;  // this thread may be new to the renderer's float mode
  std::vector<RGB> pixels;
  std::vector<PixelOrigin> origins;
  std::vector<uint8_t> scratch;
  BandUnit unit;
  try {
    while (queue_.Pop(&unit)) {
      // Nothing of the frame may be touched once its band is handed back: the main
      // thread may then drop it.
      const LaneFrame& where = unit.frame ? *unit.frame : own_;
      const Interpolator& bands = *where.bands;
      const LaneOutput& output = where.output;
      const int band = unit.band, width = bands.width();
      const double t0 = WallSeconds();
      const int y0 = bands.FirstRow(band);
      const int rows = bands.RowsIn(band);
      const uint64_t rays_before = stats_[lane].rays.Total();
      RGB* px;
      if (!output.encode && (output.keep & kBandLinear)) {
        px = output.frame->LinearRow(y0);
      } else {
        pixels.resize(static_cast<size_t>(rows) * width);
        px = pixels.data();
      }
      PixelOrigin* org = nullptr;
      if (need_origins_) {
        if (output.encode) {
          origins.resize(static_cast<size_t>(rows) * width);
          org = origins.data();
        } else {
          org = output.origins->data() + static_cast<size_t>(y0) * width;
        }
      }
      bands.RenderBand(band, px, org, &stats_[lane]);
      FinishedBand f;
      f.band = band;
      f.frame = unit.frame;
      f.rays = stats_[lane].rays.Total() - rays_before;
      if (output.encode)
        AppendBand(&f.message, output.wire, BandFacts{band, f.rays, WallSeconds() - t0, 0}, px, org,
                   width, rows);
      else
        StoreBand(band, output.keep, px, output.frame, &scratch);
      f.seconds = WallSeconds() - t0;
      busy_[lane] += f.seconds;
      bool wake;
      {
        std::lock_guard<std::mutex> l(m_);
        finished_.push_back(std::move(f));
        wake = finished_.size() >= wanted_;
      }
      if (wake) finished_cv_.notify_one();
    }
  } catch (const Error& e) {
    Fail(e.what(), e.exit_code());
  } catch (const std::exception& e) {
    Fail(e.what(), 1);
  }
}

}  // namespace rowtrace
