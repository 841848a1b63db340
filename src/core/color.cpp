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

namespace {

// thresholds[i] is the smallest linear value that encodes to i + 1.
struct EncodeTable {
  std::array<float, 255> thresholds;
  std::array<float, 256> decoded;
  EncodeTable() {
    for (int i = 0; i < 255; ++i) {
      thresholds[i] = SrgbToLinear((i + 0.5f) / 255.0f);
    }
    for (int i = 0; i < 256; ++i) decoded[i] = SrgbToLinear(i / 255.0f);
  }
};

const EncodeTable& Table() {
  static const EncodeTable table;
  return table;
}

}  // namespace

uint8_t EncodeDisplay8(float linear) {
  const auto& t = Table().thresholds;
  if (!(linear >= t[0])) return 0;  // also catches NaN
  // upper_bound: number of thresholds <= linear.
  return static_cast<uint8_t>(std::upper_bound(t.begin(), t.end(), linear) - t.begin());
}

float DecodeDisplay8(uint8_t value) { return Table().decoded[value]; }

}  // namespace rowtrace
