#include "interp/band_renderer.h"

#include <algorithm>
#include <vector>

#include "core/error.h"

namespace rowtrace {

std::string ToString(InterpMode mode) { return mode == InterpMode::kRow ? "row" : "block"; }
std::string ToString(Similarity s) { return s == Similarity::kColor ? "color" : "object"; }

BandRenderer::BandRenderer(const Renderer& renderer, const InterpSettings& settings)
    : renderer_(renderer), settings_(settings), width_(renderer.settings().width),
      height_(renderer.settings().height),
      band_height_(settings.mode == InterpMode::kBlock ? settings.step : 1) {}

int BandRenderer::RowsIn(int band) const {
  return std::min(band_height_, height_ - FirstRow(band));
}

void BandRenderer::RenderRowTraced(int y, RGB* pixels, PixelOrigin* origins,
                                   BandStats* stats) const {
  constexpr int kBatch = 64;
  int xs[kBatch];
  PixelResult results[kBatch];
  for (int x0 = 0; x0 < width_; x0 += kBatch) {
    const int n = std::min(kBatch, width_ - x0);
    for (int i = 0; i < n; ++i) xs[i] = x0 + i;
    renderer_.TracePixels(y, xs, n, results, &stats->rays);
    for (int i = 0; i < n; ++i) {
      pixels[x0 + i] = results[i].color;
      if (origins) origins[x0 + i] = PixelOrigin::kTraced;
    }
  }
  stats->traced_pixels += static_cast<uint64_t>(width_);
}

void BandRenderer::RenderBand(int band, RGB* pixels, PixelOrigin* origins, BandStats* stats) const {
  const int y0 = FirstRow(band);
  const int rows = RowsIn(band);
  if (settings_.step == 1) {
    for (int r = 0; r < rows; ++r)
      RenderRowTraced(y0 + r, pixels + static_cast<size_t>(r) * width_,
                      origins ? origins + static_cast<size_t>(r) * width_ : nullptr, stats);
    return;
  }
  throw UsageError("--step above 1 is not available yet");
}

}  // namespace rowtrace
