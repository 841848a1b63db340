#include "core/color.h"

namespace rowtrace {

float LinearToSrgb(float linear) {
  const double v = std::clamp(static_cast<double>(linear), 0.0, 1.0);
  return static_cast<float>(v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055);
}

float SrgbToLinear(float encoded) {
  const double v = std::clamp(static_cast<double>(encoded), 0.0, 1.0);
  return static_cast<float>(v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
}

float SrgbToLinearExtended(float encoded) {
  if (encoded < 0) return -SrgbToLinearExtended(-encoded);
  if (encoded <= 1) return SrgbToLinear(encoded);
  return static_cast<float>(std::pow((static_cast<double>(encoded) + 0.055) / 1.055, 2.4));
}

RGB SrgbColorToLinear(const RGB& encoded) {
  return {SrgbToLinearExtended(encoded.r), SrgbToLinearExtended(encoded.g),
          SrgbToLinearExtended(encoded.b)};
}

namespace {

// thresholds[i] is the smallest linear value that encodes to i + 1; thresholds[255] stops
// the search. start[b] is the code of b / kBuckets, where the search for any value in
// [b, b + 1) / kBuckets begins: no bucket holds more than two thresholds, so it takes at
// most two steps.
constexpr int kBuckets = 4096;  // a power of two: value * kBuckets is exact

struct EncodeTable {
  std::array<float, 256> thresholds;
  std::array<float, 256> decoded;
  std::array<uint8_t, kBuckets> start;
  EncodeTable() {
    for (int i = 0; i < 255; ++i) thresholds[i] = SrgbToLinear((i + 0.5f) / 255.0f);
    thresholds[255] = INFINITY;
    for (int i = 0; i < 256; ++i) decoded[i] = SrgbToLinear(i / 255.0f);
    for (int b = 0; b < kBuckets; ++b) {
      const float v = static_cast<float>(b) / kBuckets;
      start[b] = static_cast<uint8_t>(
          std::upper_bound(thresholds.begin(), thresholds.end() - 1, v) - thresholds.begin());
    }
  }
};

const EncodeTable& Table() {
  static const EncodeTable table;
  return table;
}

inline uint8_t Encode(const EncodeTable& table, float linear) {
  if (!(linear >= table.thresholds[0])) return 0;  // also catches NaN
  if (linear >= 1.0f) return 255;
  // The number of thresholds <= linear.
  int code = table.start[static_cast<int>(linear * kBuckets)];
  while (linear >= table.thresholds[code]) ++code;
  return static_cast<uint8_t>(code);
}

}  // namespace

uint8_t EncodeDisplay8(float linear) { return Encode(Table(), linear); }

Display8 ToDisplay8(const RGB& c) {
  const EncodeTable& table = Table();
  return {Encode(table, c.r), Encode(table, c.g), Encode(table, c.b)};
}

void EncodeDisplay8(const RGB* linear, size_t pixels, uint8_t* display) {
  const EncodeTable& table = Table();
  for (size_t i = 0; i < pixels; ++i) {
    display[3 * i] = Encode(table, linear[i].r);
    display[3 * i + 1] = Encode(table, linear[i].g);
    display[3 * i + 2] = Encode(table, linear[i].b);
  }
}

float DecodeDisplay8(uint8_t value) { return Table().decoded[value]; }

}  // namespace rowtrace
