// Linear RGB radiance and its 8-bit display encoding (sRGB transfer curve).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace rowtrace {

struct RGB {
  float r = 0, g = 0, b = 0;

  constexpr RGB() = default;
  constexpr RGB(float r_, float g_, float b_) : r(r_), g(g_), b(b_) {}
  constexpr explicit RGB(float v) : r(v), g(v), b(v) {}

  constexpr float operator[](int i) const { return i == 0 ? r : (i == 1 ? g : b); }
  constexpr RGB& operator+=(const RGB& o) {
    r += o.r;
    g += o.g;
    b += o.b;
    return *this;
  }
  constexpr RGB& operator*=(const RGB& o) {
    r *= o.r;
    g *= o.g;
    b *= o.b;
    return *this;
  }
  constexpr RGB& operator*=(float s) {
    r *= s;
    g *= s;
    b *= s;
    return *this;
  }
  constexpr bool operator==(const RGB&) const = default;

  constexpr bool IsBlack() const { return r == 0 && g == 0 && b == 0; }
  constexpr float MaxComponent() const { return std::max(r, std::max(g, b)); }
  bool IsFinite() const { return std::isfinite(r) && std::isfinite(g) && std::isfinite(b); }
};

constexpr RGB operator+(RGB a, const RGB& b) { return a += b; }
constexpr RGB operator-(const RGB& a, const RGB& b) { return {a.r - b.r, a.g - b.g, a.b - b.b}; }
constexpr RGB operator*(RGB a, const RGB& b) { return a *= b; }
constexpr RGB operator*(RGB a, float s) { return a *= s; }
constexpr RGB operator*(float s, RGB a) { return a *= s; }

// Linear interpolation a + (b - a) * t, per channel.
constexpr RGB Lerp(const RGB& a, const RGB& b, float t) {
  return {a.r + (b.r - a.r) * t, a.g + (b.g - a.g) * t, a.b + (b.b - a.b) * t};
}

// sRGB transfer function on [0,1]; values outside are clamped.
float LinearToSrgb(float linear);
float SrgbToLinear(float encoded);

// Decodes an sRGB display value (what NFF and MTL colours are) to linear. On [0, 1] this
// is SrgbToLinear, the curve whose midpoints EncodeDisplay8 rounds at, so a value v there
// comes back out of an 8-bit file as round(255 v). Outside [0, 1] the curve extends as
// extended-range sRGB does: the power segment goes on above 1 (a light brighter than
// white) and negative values mirror positive ones. Above about 1.1e16 the result is
// infinite.
float SrgbToLinearExtended(float encoded);
RGB SrgbColorToLinear(const RGB& encoded);  // per channel

// Encodes one linear channel as an 8-bit sRGB value, rounding to nearest. Exact and fast:
// a comparison against the 255 decision thresholds, so the result never depends on libm.
uint8_t EncodeDisplay8(float linear);
float DecodeDisplay8(uint8_t value);

struct Display8 {
  uint8_t r = 0, g = 0, b = 0;
  constexpr bool operator==(const Display8&) const = default;
};
// The same for each channel, and for `pixels` colours into 3 bytes each: one call and one
// look-up of the table for many channels.
Display8 ToDisplay8(const RGB& c);
void EncodeDisplay8(const RGB* linear, size_t pixels, uint8_t* display);

}  // namespace rowtrace
