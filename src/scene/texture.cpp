#include "scene/texture.h"

#include <stb_image.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"

namespace rowtrace {

namespace {

// The four texels around (u, v) and the weights between them: texel centres at half
// integers, wrapping at the edges.
struct Footprint {
  size_t at[4];  // byte offsets of the texels: (x0, y0), (x1, y0), (x0, y1), (x1, y1)
  float fx, fy;
};

int Wrap(int64_t i, int n) {
  const int64_t m = i % n;
  return static_cast<int>(m < 0 ? m + n : m);
}

Footprint FootprintOf(const Texture& t, float u, float v) {
  // Far outside [0, 1] the fraction keeps few bits; reduce first, in double.
  const double su = (static_cast<double>(u) - std::floor(u)) * t.width - 0.5;
  const double sv = (1.0 - (static_cast<double>(v) - std::floor(v))) * t.height - 0.5;
  const double x0 = std::floor(su), y0 = std::floor(sv);
  Footprint f;
  f.fx = static_cast<float>(su - x0);
  f.fy = static_cast<float>(sv - y0);
  const int xa = Wrap(static_cast<int64_t>(x0), t.width),
            xb = Wrap(static_cast<int64_t>(x0) + 1, t.width);
  const int ya = Wrap(static_cast<int64_t>(y0), t.height),
            yb = Wrap(static_cast<int64_t>(y0) + 1, t.height);
  auto offset = [&](int x, int y) { return 4 * (static_cast<size_t>(y) * t.width + x); };
  f.at[0] = offset(xa, ya);
  f.at[1] = offset(xb, ya);
  f.at[2] = offset(xa, yb);
  f.at[3] = offset(xb, yb);
  return f;
}

float Blend(const float (&c)[4], float fx, float fy) {
  const float top = c[0] + (c[1] - c[0]) * fx;
  const float bottom = c[2] + (c[3] - c[2]) * fx;
  return top + (bottom - top) * fy;
}

}  // namespace

RGB Texture::ColorAt(float u, float v) const {
  if (width <= 0 || height <= 0 || !std::isfinite(u) || !std::isfinite(v)) return RGB(0);
  const Footprint f = FootprintOf(*this, u, v);
  float channel[3][4];
  for (int k = 0; k < 4; ++k)
    for (int c = 0; c < 3; ++c) channel[c][k] = DecodeDisplay8(rgba[f.at[k] + c]);
  return RGB(Blend(channel[0], f.fx, f.fy), Blend(channel[1], f.fx, f.fy),
             Blend(channel[2], f.fx, f.fy));
}

float Texture::AlphaAt(float u, float v) const {
  if (width <= 0 || height <= 0 || !std::isfinite(u) || !std::isfinite(v)) return 1;
  const Footprint f = FootprintOf(*this, u, v);
  const int c = grey_alpha ? 0 : 3;
  float a[4];
  for (int k = 0; k < 4; ++k) a[k] = rgba[f.at[k] + c] / 255.0f;
  return Blend(a, f.fx, f.fy);
}

namespace {

// stb's reason for its last failure; some paths (a file cut off) leave it empty.
std::string StbReason() {
  const char* reason = stbi_failure_reason();
  return reason && *reason ? reason : "the file is cut off or corrupt";
}

// Netpbm's binary PGM (P5) and PPM (P6), read here rather than by stb_image, whose 2.27
// (Debian's) reads a 16-bit one past its buffer and in the wrong byte order, overflows an int
// on a long number in the header, and leaves the texels of a file cut off uninitialised.
// The header: the magic, then width, height and maxval, each after whitespace and `#`
// comments, and one whitespace byte before the samples: one or two bytes each (two,
// big-endian, when maxval is over 255), scaled from [0, maxval] to [0, 255].
class PortableMap {
 public:
  PortableMap(const std::string& bytes, const std::string& name, const std::string& where)
      : bytes_(bytes), prefix_(where + ": texture " + Quoted(name)) {}

  static bool Is(const std::string& bytes) {
    return bytes.size() >= 2 && bytes[0] == 'P' && bytes[1] >= '1' && bytes[1] <= '7';
  }

  Texture Decode(const std::string& name, int64_t max_texels) {
    const char kind = bytes_[1];
    if (kind == '2' || kind == '3')
      Refuse(std::string("ASCII ") + (kind == '2' ? "PGM (P2)" : "PPM (P3)") +
             " is not read; convert it to binary (" + (kind == '2' ? "P5" : "P6") + ")");
    if (kind != '5' && kind != '6')
      Refuse(std::string("a Netpbm P") + kind +
             " file; only binary PGM (P5) and PPM (P6) are read");
    at_ = 2;
    const int64_t w = Number("width"), h = Number("height"), maxval = Number("maxval");
    if (at_ >= bytes_.size() || !IsSpace(bytes_[at_])) Refuse("a bad header");
    ++at_;
    if (maxval < 1 || maxval > 65535)
      Refuse("maxval " + std::to_string(maxval) + ": must be 1 to 65535");
    if (w == 0 || h == 0)
      Refuse("the image is " + std::to_string(w) + "x" + std::to_string(h) + " texels");
    if (w * h > max_texels)
      throw InputError(prefix_ + " is " + std::to_string(w) + "x" + std::to_string(h) +
                       ": too large (at most " + std::to_string(max_texels) + " texels" +
                       (max_texels < kMaxTextureTexels ? " left for the scene's textures" : "") +
                       ")");
    const int channels = kind == '6' ? 3 : 1, sample_bytes = maxval > 255 ? 2 : 1;
    const size_t texels = static_cast<size_t>(w) * static_cast<size_t>(h);
    const size_t need = texels * channels * sample_bytes;
    if (bytes_.size() - at_ < need)
      Refuse("the file is cut off (" + std::to_string(bytes_.size() - at_) + " of the " +
             std::to_string(need) + " bytes of its texels)");
    Texture t;
    t.name = name;
    t.width = static_cast<int32_t>(w);
    t.height = static_cast<int32_t>(h);
    t.grey_alpha = true;
    t.rgba.resize(4 * texels);
    const auto* in = reinterpret_cast<const uint8_t*>(bytes_.data()) + at_;
    auto sample = [&] {
      int64_t v = *in++;
      if (sample_bytes == 2) v = v << 8 | *in++;
      return static_cast<uint8_t>((std::min(v, maxval) * 255 + maxval / 2) / maxval);
    };
    for (size_t i = 0; i < texels; ++i) {
      uint8_t* out = &t.rgba[4 * i];
      out[0] = sample();
      out[1] = channels == 3 ? sample() : out[0];
      out[2] = channels == 3 ? sample() : out[0];
      out[3] = 255;
    }
    return t;
  }

 private:
  static bool IsSpace(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\v' || c == '\f' || c == '\r';
  }
  // A decimal number after whitespace and comments; beyond 2^31 it stays there (too large
  // for anything).
  int64_t Number(const char* what) {
    for (;;) {
      while (at_ < bytes_.size() && IsSpace(bytes_[at_])) ++at_;
      if (at_ >= bytes_.size() || bytes_[at_] != '#') break;
      while (at_ < bytes_.size() && bytes_[at_] != '\n' && bytes_[at_] != '\r') ++at_;
    }
    if (at_ >= bytes_.size() || bytes_[at_] < '0' || bytes_[at_] > '9')
      Refuse(std::string("a bad header: no ") + what);
    int64_t v = 0;
    for (; at_ < bytes_.size() && bytes_[at_] >= '0' && bytes_[at_] <= '9'; ++at_)
      v = std::min<int64_t>(v * 10 + (bytes_[at_] - '0'), int64_t{1} << 31);
    return v;
  }
  [[noreturn]] void Refuse(const std::string& why) const {
    throw InputError(prefix_ + ": cannot decode: " + why);
  }

  const std::string& bytes_;
  std::string prefix_;
  size_t at_ = 0;
};

// What in a JPEG would make stb_image 2.27 (Debian's) read or write memory it should not,
// or empty: a Huffman table of more than 256 codes, which it writes past the table's arrays,
// already in stbi_info (fixed in 2.28); a scan that decodes with a Huffman table, or a
// component whose quantisation table, no segment before it defined, which it reads from
// memory never written (index out of bounds in its decoder, found by fuzz/fuzz_texture).
// The markers are followed as stb finds them: a segment's length to the next (stb skips
// bytes before the 0xff), and through a scan's entropy-coded data to the first 0xff that is
// not a stuffed 0 or a restart. The walk ends where stb would stop: at the end of the image,
// or at a marker or a table that it refuses.
std::string JpegProblem(const std::string& bytes) {
  const size_t n = bytes.size();
  auto byte = [&](size_t i) -> size_t { return i < n ? static_cast<uint8_t>(bytes[i]) : 0; };
  // The code of the marker at `i` (0xff, any fill 0xff, the code), `i` moved past it; -1
  // where there is none.
  auto marker = [&](size_t& i) -> int {
    if (i >= n || byte(i) != 0xff) return -1;
    while (i < n && byte(i) == 0xff) ++i;
    return i < n ? static_cast<int>(byte(i++)) : -1;
  };
  size_t i = 0;
  if (marker(i) != 0xd8) return {};        // no SOI: not a JPEG to stb
  bool huffman[2][4] = {}, quant[4] = {};  // defined so far: [DC, AC][id], [id]
  struct Component {
    size_t id, quant;
  };
  std::vector<Component> components;  // from the frame header, once read
  bool progressive = false, in_scan = false;
  while (i < n) {
    while (i < n && byte(i) != 0xff) ++i;
    const int m = marker(i);
    if (m < 0) return {};
    if (in_scan && (m == 0 || (m >= 0xd0 && m <= 0xd7))) continue;  // a stuffed 0xff, a restart
    in_scan = false;
    // What stb reads: DHT, DQT, DRI, APPn, COM, SOF0-2, SOS, DNL; it refuses the rest and
    // stops at EOI.
    const bool known = m == 0xc4 || m == 0xdb || m == 0xdd || (m >= 0xe0 && m <= 0xef) ||
                       m == 0xfe || (m >= 0xc0 && m <= 0xc2) || m == 0xda || m == 0xdc;
    if (!known) return {};
    const size_t length = byte(i) << 8 | byte(i + 1);
    if (length < 2) return {};
    size_t at = i + 2, left = length - 2;
    if (m == 0xc4) {  // DHT: its tables, read as stb does, bytes past the end being 0
      while (left > 0) {
        const size_t q = byte(at);
        if (q >> 4 > 1 || (q & 15) > 3) return {};
        size_t codes = 0;
        for (size_t k = 1; k <= 16; ++k) codes += byte(at + k);
        if (codes > 256) return "a JPEG Huffman table of more than 256 codes";
        if (17 + codes > left) return {};  // past the segment: refused by stb
        huffman[q >> 4][q & 15] = true;
        at += 17 + codes;
        left -= 17 + codes;
      }
    } else if (m == 0xdb) {  // DQT
      while (left > 0) {
        const size_t q = byte(at), size = q >> 4 ? 129 : 65;
        if (q >> 4 > 1 || (q & 15) > 3 || size > left) return {};
        quant[q & 15] = true;
        at += size;
        left -= size;
      }
    } else if (m >= 0xc0 && m <= 0xc2) {  // SOF: a second one is refused by stb
      if (!components.empty()) return {};
      progressive = m == 0xc2;
      for (size_t k = 0, count = byte(at + 5); k < count; ++k)
        components.push_back({byte(at + 6 + 3 * k), byte(at + 8 + 3 * k)});
      if (components.empty()) return {};
    } else if (m == 0xda) {  // SOS: what its decoding reads
      if (components.empty()) return {};
      const size_t count = byte(at);
      const size_t spectrum_start = byte(at + 1 + 2 * count), high = byte(at + 3 + 2 * count) >> 4;
      for (size_t k = 0; k < count; ++k) {
        const size_t id = byte(at + 1 + 2 * k), tables = byte(at + 2 + 2 * k);
        const size_t dc = tables >> 4, ac = tables & 15;
        size_t which = 0;
        while (which < components.size() && components[which].id != id) ++which;
        if (which == components.size() || dc > 3 || ac > 3 || components[which].quant > 3)
          return {};
        const bool uses_dc = !progressive || (spectrum_start == 0 && high == 0);
        const bool uses_ac = !progressive || spectrum_start > 0;
        if ((uses_dc && !huffman[0][dc]) || (uses_ac && !huffman[1][ac]))
          return "a JPEG scan uses a Huffman table that no segment before it defined";
        if (!quant[components[which].quant])
          return "a JPEG component's quantisation table is not defined before its scan";
      }
    }
    i += length;
    in_scan = m == 0xda;
  }
  return {};
}

// A PNG chunk, before IEND, longer than the bytes after it: stb_image 2.27 grows its buffer
// for an IDAT chunk to the chunk's length before it reads it, to 2 GiB and more for a file of
// a few bytes (out of memory in fuzz/fuzz_texture; 2.28 caps a chunk at 1 GiB). stb refuses
// such a file anyway, once it finds the bytes missing.
bool PngChunkPastTheEnd(const std::string& bytes) {
  static const char kPng[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 8 || bytes.compare(0, 8, kPng, 8) != 0) return false;
  auto be32 = [&](size_t at) {
    uint32_t v = 0;
    for (size_t k = 0; k < 4; ++k) v = v << 8 | static_cast<uint8_t>(bytes[at + k]);
    return v;
  };
  for (size_t at = 8; at + 8 <= bytes.size();) {
    const uint32_t length = be32(at);
    if (bytes.compare(at + 4, 4, "IEND") == 0) return false;
    if (length > bytes.size() - (at + 8)) return true;
    at += 12 + static_cast<size_t>(length);  // length, type, data, CRC
  }
  return false;
}

// Empty, or how many of the bytes of its texels an uncompressed true-colour or grey TGA
// lacks: stb_image 2.27 copies the rows that are there and leaves the others as malloc gave
// them, so that a file cut off showed whatever memory held. (Its other TGA paths read a
// missing byte as 0.) A file whose second byte, the colour-map type, is 0 is a TGA to stb or
// nothing.
std::string TgaCutOff(const std::string& bytes) {
  if (bytes.size() < 18) return {};
  auto b = [&](size_t i) -> size_t { return static_cast<uint8_t>(bytes[i]); };
  const size_t type = b(2), bits = b(16), w = b(12) | b(13) << 8, h = b(14) | b(15) << 8;
  if (b(1) != 0 || (type != 2 && type != 3)) return {};
  const size_t comp = bits == 8                  ? 1
                      : bits == 16 && type == 3  ? 2
                      : bits == 24 || bits == 32 ? bits / 8
                                                 : 0;  // 15 and 16-bit colour: read by bytes
  const size_t start = 18 + b(0), need = w * h * comp;
  if (comp == 0 || need == 0 || bytes.size() >= start + need) return {};
  return "the file is cut off (" + std::to_string(bytes.size() > start ? bytes.size() - start : 0) +
         " of the " + std::to_string(need) + " bytes of its texels)";
}

}  // namespace

Texture DecodeTexture(const std::string& bytes, const std::string& name, const std::string& where,
                      int64_t max_texels) {
  max_texels = std::min(max_texels, kMaxTextureTexels);
  if (bytes.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
    throw InputError(where + ": texture " + Quoted(name) + " is larger than 2 GiB");
  if (PortableMap::Is(bytes)) return PortableMap(bytes, name, where).Decode(name, max_texels);
  if (PngChunkPastTheEnd(bytes))
    throw InputError(where + ": texture " + Quoted(name) +
                     ": cannot decode: the file is cut off (a PNG chunk runs past its end)");
  if (const std::string cut = TgaCutOff(bytes); !cut.empty())
    throw InputError(where + ": texture " + Quoted(name) + ": cannot decode: " + cut);
  if (const std::string problem = JpegProblem(bytes); !problem.empty())
    throw InputError(where + ": texture " + Quoted(name) + ": cannot decode: " + problem);
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int size = static_cast<int>(bytes.size());
  int w = 0, h = 0, channels = 0;
  if (!stbi_info_from_memory(data, size, &w, &h, &channels)) {
    // stb tries every format in turn and keeps the last one's reason, "unknown image type",
    // even for a PNG it refused as too large: such a PNG's header gives its size here.
    static const char kPng[] = "\x89PNG\r\n\x1a\n";
    if (bytes.size() >= 24 && bytes.compare(0, 8, kPng, 8) == 0) {
      auto be32 = [&](size_t at) {
        uint32_t v = 0;
        for (size_t i = 0; i < 4; ++i) v = v << 8 | static_cast<uint8_t>(bytes[at + i]);
        return v;
      };
      w = static_cast<int>(std::min<uint32_t>(be32(16), INT32_MAX));
      h = static_cast<int>(std::min<uint32_t>(be32(20), INT32_MAX));
    }
    if (!(w > 0 && h > 0 && int64_t{w} * h > max_texels))
      throw InputError(where + ": texture " + Quoted(name) + ": cannot decode: " + StbReason());
  }
  if (w <= 0 || h <= 0 || int64_t{w} * h > max_texels)
    throw InputError(
        where + ": texture " + Quoted(name) + " is " + std::to_string(w) + "x" + std::to_string(h) +
        ": too large (at most " + std::to_string(max_texels) + " texels" +
        (max_texels < kMaxTextureTexels ? " left for the scene's textures" : "") + ")");
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(
      stbi_load_from_memory(data, size, &w, &h, &channels, 4), stbi_image_free);
  if (!pixels)
    throw InputError(where + ": texture " + Quoted(name) + ": cannot decode: " + StbReason());
  Texture t;
  t.name = name;
  t.width = w;
  t.height = h;
  t.grey_alpha = channels == 1 || channels == 3;
  t.rgba.assign(pixels.get(), pixels.get() + 4 * static_cast<size_t>(w) * h);
  return t;
}

}  // namespace rowtrace
