// Where a pixel's samples fall: a pure function of the pixel, the sample's index and the
// seed, over the counter-based hash (core/hash_rng.h), so that no sample depends on which
// thread or rank took it. Uniform sampling jitters each sample in its own cell of an n x n
// grid; adaptive sampling takes the cells of the largest grid in an order that spreads
// every prefix over the pixel, in rounds of doubling counts.
#pragma once

#include <cstdint>
#include <vector>

#include "core/check.h"
#include "core/hash_rng.h"
#include "render/render_settings.h"

namespace rowtrace {

// The side of the n x n grid of a pixel's `samples` stratified samples; 0 when `samples`
// is not a perfect square.
int SampleGridSide(int samples);

class Sampler {
 public:
  explicit Sampler(const RenderSettings& settings);

  bool Adaptive() const { return adaptive_max_ > 0; }
  int grid() const { return grid_; }  // sqrt(samples_per_pixel), or sqrt(adaptive_max)

  // Uniform sampling: the sample in cell (cx, cy) = (sample % grid, sample / grid), which a
  // caller walking the samples in order keeps itself.
  SampleOffset Uniform(uint64_t pixel_hash, uint32_t sample, uint32_t cx, uint32_t cy) const {
    DCHECK(cx < static_cast<uint32_t>(grid_) && cy < static_cast<uint32_t>(grid_));
    return StratifiedSampleInCell(pixel_hash, sample, cx, cy, static_cast<uint32_t>(grid_));
  }
  // Adaptive sampling: inner sample `sample` of a refined pixel.
  SampleOffset AdaptiveInner(uint64_t pixel_hash, int sample) const;

  // Samples a pixel of round `round` took; uniform sampling has round 0 only, adaptive
  // sampling's round 0 is the pixel's four corners.
  int RoundSamples(int round) const;
  static constexpr int kMaxRounds = 16;
  // The samples a refined pixel takes in its first round, and that round's number.
  int FirstRoundSamples() const;
  int FirstRound() const;

 private:
  int samples_per_pixel_, adaptive_max_, adaptive_min_;
  int grid_;
  std::vector<uint16_t> cell_order_;  // adaptive sampling: sample i lies in cell cell_order_[i]
};

}  // namespace rowtrace
