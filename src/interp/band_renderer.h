// Renders the image in bands of rows, tracing every pixel or only some and interpolating
// the rest. A band is the unit of work handed to threads and ranks: its pixels depend on
// nothing outside it, so the image is the same however bands are shared out.
#pragma once

#include <cstdint>
#include <string>

#include "core/color.h"
#include "render/renderer.h"

namespace rowtrace {

enum class InterpMode { kRow, kBlock };
enum class Similarity { kColor, kObject };

struct InterpSettings {
  int step = 1;        // distance between key pixels; 1 traces every pixel
  int koef = 3;        // largest per-channel difference of the ends, in 8-bit display units
  InterpMode mode = InterpMode::kRow;
  Similarity similar = Similarity::kObject;
  bool thin_guard = true;  // guard against thin objects between key pixels (object mode)
};

std::string ToString(InterpMode mode);
std::string ToString(Similarity similarity);

// How a pixel got its value, for the traced-pixel map.
enum class PixelOrigin : uint8_t {
  kTraced = 0,           // a key pixel, or step 1
  kInterpolated = 1,     // filled from key pixels
  kTracedAfterTest = 2,  // traced because the similarity test failed
};

struct BandStats {
  RayStats rays;
  uint64_t traced_pixels = 0;
  uint64_t interpolated_pixels = 0;

  BandStats& operator+=(const BandStats& o) {
    rays += o.rays;
    traced_pixels += o.traced_pixels;
    interpolated_pixels += o.interpolated_pixels;
    return *this;
  }
};

class BandRenderer {
 public:
  BandRenderer(const Renderer& renderer, const InterpSettings& settings);

  int width() const { return width_; }
  int height() const { return height_; }
  int BandHeight() const { return band_height_; }
  int BandCount() const { return (height_ + band_height_ - 1) / band_height_; }
  int FirstRow(int band) const { return band * band_height_; }
  int RowsIn(int band) const;

  // Renders band `band` into `pixels` (RowsIn(band) rows of width() pixels, row-major) and
  // `origins` (the same layout; may be null).
  void RenderBand(int band, RGB* pixels, PixelOrigin* origins, BandStats* stats) const;

 private:
  void RenderRowTraced(int y, RGB* pixels, PixelOrigin* origins, BandStats* stats) const;

  const Renderer& renderer_;
  InterpSettings settings_;
  int width_, height_;
  int band_height_;
};

}  // namespace rowtrace
