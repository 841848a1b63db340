// Renders the image in bands of rows, tracing every pixel or only some and interpolating
// the rest. A band is the unit of work handed to threads and ranks: its pixels depend on
// nothing outside it, so the image is the same however bands are shared out.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "core/color.h"
#include "interp/probe_map.h"
#include "render/camera.h"
#include "render/renderer.h"

namespace rowtrace {

// kRow is the paper's: a row's segment whose ends fail the test is traced whole. kBisect
// traces its middle pixel instead and tests the two halves again, level by level. kBlock
// works over KxK blocks.
enum class InterpMode { kRow, kBisect, kBlock };
// kSurface compares what the ends' rays hit alone, not their colours: for images whose
// colours differ by noise (ambient occlusion, area lights, a lens), where the colour test
// reads noise as an edge. It does not see a point light's hard shadow edge.
enum class Similarity { kColor, kObject, kSurface };

struct InterpSettings {
  int step = 1;  // distance between key pixels; 1 traces every pixel
  int threshold =
      3;  // the paper's koef: largest per-channel difference of the ends, in 8-bit display units
  InterpMode mode = InterpMode::kRow;
  Similarity similar = Similarity::kObject;
  bool thin_guard = true;  // guard against thin objects between key pixels (object, surface)
};

std::string ToString(InterpMode mode);
std::string ToString(Similarity similarity);

// How a pixel got its value, for the traced-pixel map.
enum class PixelOrigin : uint8_t {
  kTraced = 0,           // a key pixel, or step 1
  kInterpolated = 1,     // filled from key pixels
  kTracedAfterTest = 2,  // traced because the similarity test failed
};
// A traced pixel's map entry also holds its adaptive sampling round above these two bits.
inline PixelOrigin OriginKind(PixelOrigin o) {
  return static_cast<PixelOrigin>(static_cast<uint8_t>(o) & 3);
}
inline int OriginRound(PixelOrigin o) { return static_cast<uint8_t>(o) >> 2; }
inline PixelOrigin WithRound(PixelOrigin kind, int round) {
  return static_cast<PixelOrigin>(static_cast<uint8_t>(kind) | static_cast<uint8_t>(round << 2));
}

struct BandStats {
  RayStats rays;
  uint64_t traced_pixels = 0;
  uint64_t interpolated_pixels = 0;
  uint64_t probe_rays = 0;  // the thin-object guard's primary rays, not in `rays`
  // Traced pixels by PixelResult::round: Renderer::RoundSamples(r) samples each.
  uint64_t pixels_by_round[Renderer::kMaxRounds] = {};

  BandStats& operator+=(const BandStats& o) {
    rays += o.rays;
    traced_pixels += o.traced_pixels;
    interpolated_pixels += o.interpolated_pixels;
    probe_rays += o.probe_rays;
    for (int r = 0; r < Renderer::kMaxRounds; ++r) pixels_by_round[r] += o.pixels_by_round[r];
    return *this;
  }
};

// What one probe ray saw: the object its first hit belongs to, and a key of the surface
// there (object, material and which colour of a checker pigment), equal for two hits
// exactly when they lie on the same object, material and pigment colour.
struct ProbeHit {
  uint32_t object = kNoObject;
  uint32_t surface = 0;
};
// What a probe whose ray hits nothing reports.
ProbeHit MissedProbe();

// Where the interpolation gets its pixels from: the renderer, or a synthetic image in tests.
class PixelSource {
 public:
  virtual ~PixelSource() = default;
  // Traces pixels (xs[i], y) with all their samples, as Renderer::TracePixels.
  virtual void Trace(int y, const int* xs, int count, PixelResult* out, RayStats* stats) const = 0;
  // What the first sample ray of pixel (xs[i], y) hits first: the same ray, and so the same
  // object, as PixelResult::object of a full trace, without any shading.
  virtual void Probe(int y, const int* xs, int count, ProbeHit* out) const = 0;
  // What Probe is known to report for pixels [x0, x1] x [y0, y1] without casting a ray, as
  // ProbeMap::Probes.
  virtual Footprint ProbeFootprint(int /*x0*/, int /*y0*/, int /*x1*/, int /*y1*/,
                                   uint32_t* /*keys*/, int* count) const {
    *count = 0;
    return Footprint::kUnknown;
  }
  // Trace, and for each traced pixel what Probe would report for it. A source that can read
  // it off the trace's own first sample casts no probe ray; `probe_rays` counts those cast.
  virtual void TraceAndProbe(int y, const int* xs, int count, PixelResult* out, ProbeHit* probes,
                             RayStats* stats, uint64_t* probe_rays) const {
    Trace(y, xs, count, out, stats);
    Probe(y, xs, count, probes);
    *probe_rays += static_cast<uint64_t>(count);
  }
};

// The renderer as a PixelSource; probes go to the intersector in packets.
class RendererSource : public PixelSource {
 public:
  explicit RendererSource(const Renderer& renderer);
  void Trace(int y, const int* xs, int count, PixelResult* out, RayStats* stats) const override;
  void Probe(int y, const int* xs, int count, ProbeHit* out) const override;
  Footprint ProbeFootprint(int x0, int y0, int x1, int y1, uint32_t* keys,
                           int* count) const override;
  void TraceAndProbe(int y, const int* xs, int count, PixelResult* out, ProbeHit* probes,
                     RayStats* stats, uint64_t* probe_rays) const override;

 private:
  const Renderer& renderer_;
  // Made on the first footprint asked for: it reads every object's bounds, which for a big
  // mesh is a pass over its vertices that a render without the guard would pay each frame.
  mutable std::once_flag map_made_;
  mutable std::unique_ptr<ProbeMap> map_;
};

class Interpolator {
 public:
  Interpolator(const Renderer& renderer, const InterpSettings& settings);
  // Interpolates pixels of `source`, an image of width x height.
  Interpolator(std::shared_ptr<const PixelSource> source, int width, int height,
               const InterpSettings& settings);

  int width() const { return width_; }
  int height() const { return height_; }
  int BandHeight() const { return band_height_; }
  int BandCount() const { return (height_ + band_height_ - 1) / band_height_; }
  int FirstRow(int band) const { return band * band_height_; }
  int RowsIn(int band) const;
  const InterpSettings& settings() const { return settings_; }
  const PixelSource& source() const { return *source_; }
  bool GuardOn() const { return settings_.thin_guard && settings_.step > 1; }

  // Renders band `band` into `pixels` (RowsIn(band) rows of width() pixels, row-major) and
  // `origins` (the same layout; may be null). Allocates nothing once a thread has rendered
  // its first band.
  void RenderBand(int band, RGB* pixels, PixelOrigin* origins, BandStats* stats) const;

  struct WorkingMemory;  // per thread, of Interpolate

 private:
  void RenderRowTraced(int y, RGB* pixels, PixelOrigin* origins, BandStats* stats) const;
  void Interpolate(int band, RGB* pixels, PixelOrigin* origins, BandStats* stats) const;

  std::shared_ptr<const PixelSource> source_;
  InterpSettings settings_;
  int width_, height_;
  int band_height_;
  uint64_t id_;  // unique to this renderer: names the key rows a thread keeps for its next band
};

// Key pixel columns of a row of `width` at step `step`: 0, step, 2 step, ... and width - 1.
// Writes them to `keys` (room for KeyCount) and returns how many there are.
int KeyCount(int width, int step);
int KeyColumns(int width, int step, int* keys);

}  // namespace rowtrace
