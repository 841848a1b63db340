// A frame's pixels as the root gathered them. Each band arrives in one of three forms:
// linear float rows, 8-bit sRGB rows, or an encoded PNG segment; the image writer takes
// each band in the form it finds, so no form is converted twice and none is converted at
// all where the band arrived in the form the file needs.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/image.h"
#include "core/png_segment.h"

namespace rowtrace {

enum BandForm : uint8_t {
  kBandMissing = 0,
  kBandLinear = 1,   // rows in `linear`
  kBandDisplay = 2,  // rows in `display`
  kBandPng = 4,      // `segments[band]`
};

struct FramePixels {
  FramePixels() = default;
  // An image whose rows form bands of `band_height` rows. Storage for a form is made by
  // Allocate, before threads fill bands in, so a frame gathered as PNG segments holds no
  // float image.
  FramePixels(int width, int height, int band_height)
      : width(width),
        height(height),
        band_height(band_height),
        forms(static_cast<size_t>((height + band_height - 1) / band_height), kBandMissing) {}
  // A finished image, all of it linear, in bands of `band_height` rows.
  static FramePixels FromImage(Image image, int band_height) {
    FramePixels p(image.width(), image.height(), band_height);
    p.linear = std::move(image);
    for (uint8_t& f : p.forms) f = kBandLinear;
    return p;
  }

  int width = 0, height = 0, band_height = 1;
  Image linear;
  std::vector<uint8_t> display;      // 3 bytes a pixel, row-major
  std::vector<PngSegment> segments;  // one per band
  std::vector<uint8_t> forms;        // BandForm bits, one per band

  int bands() const { return static_cast<int>(forms.size()); }
  int FirstRow(int band) const { return band * band_height; }
  int RowsIn(int band) const { return std::min(band_height, height - FirstRow(band)); }
  bool Has(int band, BandForm form) const { return (forms[band] & form) != 0; }
  bool AllHave(BandForm form) const {
    for (uint8_t f : forms)
      if (!(f & form)) return false;
    return true;
  }

  // `forms_used`: BandForm bits.
  void Allocate(uint8_t forms_used) {
    if ((forms_used & kBandLinear) && linear.width() == 0) linear = Image(width, height);
    if ((forms_used & kBandDisplay) && display.empty())
      display.resize(static_cast<size_t>(width) * height * 3);
    if ((forms_used & kBandPng) && segments.empty()) segments.resize(forms.size());
  }
  RGB* LinearRow(int y) { return linear.row(y); }
  const RGB* LinearRow(int y) const { return linear.row(y); }
  uint8_t* DisplayRow(int y) { return display.data() + static_cast<size_t>(y) * width * 3; }
  const uint8_t* DisplayRow(int y) const {
    return display.data() + static_cast<size_t>(y) * width * 3;
  }
};

}  // namespace rowtrace
