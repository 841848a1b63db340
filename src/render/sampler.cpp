#include "render/sampler.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace rowtrace {

int SampleGridSide(int samples) {
  const int r = static_cast<int>(std::lround(std::sqrt(static_cast<double>(samples))));
  return r * r == samples ? r : 0;
}

namespace {

// The cells of an n x n grid in greedy farthest-point order, ties to the lowest index.
// Distances wrap around the pixel, so the first cells do not crowd its corners: every
// prefix of the order spreads over the whole pixel (4 of 16 take one cell per quadrant).
std::vector<uint16_t> SpreadCellOrder(int n) {
  const int cells = n * n;
  std::vector<uint16_t> order;
  order.reserve(static_cast<size_t>(cells));
  std::vector<int> dist2(static_cast<size_t>(cells), std::numeric_limits<int>::max());
  int next = (n / 4) * n + n / 4;
  while (next >= 0) {
    order.push_back(static_cast<uint16_t>(next));
    dist2[next] = -1;
    const int px = next % n, py = next / n;
    int best = -1, best_d = -1;
    for (int c = 0; c < cells; ++c) {
      if (dist2[c] < 0) continue;
      int dx = std::abs(c % n - px), dy = std::abs(c / n - py);
      dx = std::min(dx, n - dx);
      dy = std::min(dy, n - dy);
      dist2[c] = std::min(dist2[c], dx * dx + dy * dy);
      if (dist2[c] > best_d) {
        best_d = dist2[c];
        best = c;
      }
    }
    next = best;
  }
  return order;
}

}  // namespace

Sampler::Sampler(const RenderSettings& settings)
    : samples_per_pixel_(settings.samples_per_pixel),
      adaptive_max_(settings.adaptive_max),
      adaptive_min_(settings.adaptive_min),
      grid_(SampleGridSide(settings.adaptive_max > 0 ? settings.adaptive_max
                                                     : settings.samples_per_pixel)) {
  if (adaptive_max_ > 0) cell_order_ = SpreadCellOrder(grid_);
}

SampleOffset Sampler::AdaptiveInner(uint64_t pixel_hash, int sample) const {
  const uint32_t cell = cell_order_[static_cast<size_t>(sample)];
  const auto n = static_cast<uint32_t>(grid_);
  return StratifiedSampleInCell(pixel_hash, static_cast<uint32_t>(sample), cell % n, cell / n, n);
}

int Sampler::RoundSamples(int round) const {
  if (!Adaptive()) return samples_per_pixel_;
  if (round == 0) return 4;  // the pixel's corners
  return std::min(adaptive_max_, adaptive_min_ << (round - 1));
}

// A refined pixel's corners hit different things or disagree in colour, so it takes at
// least 4 x the minimum, and takes those at once: in rounds of the minimum and its doubles
// they would share packets with samples of pixels further along the row, which on balls-4
// cost Embree half as much again a ray.
int Sampler::FirstRoundSamples() const {
  return std::min(adaptive_max_, 4 * std::min(adaptive_min_, adaptive_max_));
}

int Sampler::FirstRound() const {
  int round = 1;
  while (RoundSamples(round) < FirstRoundSamples()) ++round;
  return round;
}

}  // namespace rowtrace
