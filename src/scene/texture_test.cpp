#include "scene/texture.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.h"
#include "scene/png_bytes_test.h"

namespace rowtrace {
namespace {

std::string ErrorOf(const std::string& bytes) {
  try {
    DecodeTexture(bytes, "t.png", "a.mtl:3");
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// A 2x1 image, black and white: texel centres sit at u = 1/4 and 3/4; between them the
// colour is blended in linear light, not in the file's sRGB values.
TEST(Texture, BilinearInLinearLightAndRepeating) {
  const Texture t = DecodeTexture(Png(2, 1, 3, {0, 0, 0, 255, 255, 255}), "t.png", "here");
  ASSERT_EQ(t.width, 2);
  ASSERT_EQ(t.height, 1);
  EXPECT_TRUE(t.grey_alpha);
  EXPECT_EQ(t.ColorAt(0.25f, 0.5f), RGB(0));
  EXPECT_EQ(t.ColorAt(0.75f, 0.5f), RGB(1));
  EXPECT_NEAR(t.ColorAt(0.5f, 0.5f).r, 0.5f, 1e-6f);
  EXPECT_NEAR(t.ColorAt(0.375f, 0.5f).g, 0.25f, 1e-6f);
  // The image repeats: u = 1.25 and -0.75 are u = 0.25; u = 0 lies between the two
  // texels, across the wrap.
  EXPECT_EQ(t.ColorAt(1.25f, 0.5f), RGB(0));
  EXPECT_EQ(t.ColorAt(-0.75f, 7.5f), RGB(0));
  EXPECT_NEAR(t.ColorAt(0.0f, 0.5f).b, 0.5f, 1e-6f);
}

// Rows run from the top of the image, v from its bottom; a mid grey decodes from sRGB.
TEST(Texture, VCountsFromTheBottomAndColoursDecode) {
  const Texture t = DecodeTexture(Png(1, 2, 4, {188, 0, 0, 255, 0, 0, 255, 0}), "t.png", "here");
  EXPECT_FALSE(t.grey_alpha);
  EXPECT_NEAR(t.ColorAt(0.5f, 0.75f).r, DecodeDisplay8(188), 1e-7f);  // the top row
  EXPECT_NEAR(t.ColorAt(0.5f, 0.75f).r, 0.5f, 0.01f);
  EXPECT_EQ(t.ColorAt(0.5f, 0.25f), RGB(0, 0, 1));
  EXPECT_EQ(t.AlphaAt(0.5f, 0.75f), 1.0f);
  EXPECT_EQ(t.AlphaAt(0.5f, 0.25f), 0.0f);
  EXPECT_NEAR(t.AlphaAt(0.5f, 0.5f), 0.5f, 1e-6f);
}

TEST(Texture, GreyImagesCutOutByTheirValue) {
  const Texture t = DecodeTexture(Png(2, 1, 1, {0, 255}), "t.png", "here");
  EXPECT_TRUE(t.grey_alpha);
  EXPECT_EQ(t.AlphaAt(0.25f, 0.5f), 0.0f);
  EXPECT_EQ(t.AlphaAt(0.75f, 0.5f), 1.0f);
}

TEST(Texture, RefusesGarbageAndImagesTooLarge) {
  EXPECT_EQ(ErrorOf("not an image"), "a.mtl:3: texture 't.png': cannot decode: unknown image type");
  // A PNG whose header claims 9000 x 9000 texels: refused from the header, before decoding.
  std::string big = Png(1, 1, 1, {0});
  const unsigned char dims[8] = {0, 0, 0x23, 0x28, 0, 0, 0x23, 0x28};  // 9000, big-endian
  big.replace(16, 8, reinterpret_cast<const char*>(dims), 8);
  EXPECT_EQ(ErrorOf(big),
            "a.mtl:3: texture 't.png' is 9000x9000: too large (at most 67108864 texels)");
  // 100000 x 100000: stb refuses it in its header check and then reports the last format
  // it tried; the size still reaches the message.
  const unsigned char huge[8] = {0, 0x01, 0x86, 0xa0, 0, 0x01, 0x86, 0xa0};
  big.replace(16, 8, reinterpret_cast<const char*>(huge), 8);
  EXPECT_EQ(ErrorOf(big),
            "a.mtl:3: texture 't.png' is 100000x100000: too large (at most 67108864 texels)");
  // Cut off after its header: stb gives no reason of its own.
  EXPECT_EQ(ErrorOf(Png(2, 2, 3, std::vector<uint8_t>(12, 0)).substr(0, 33)),
            "a.mtl:3: texture 't.png': cannot decode: the file is cut off or corrupt");
}

// A 16-bit PGM and PPM (maxval over 255): big-endian samples, scaled to 8 bits. stb_image
// 2.27 read them past its buffer (found by fuzz/fuzz_texture) and in the wrong byte order.
TEST(Texture, SixteenBitPortableMapsDecode) {
  auto be16 = [](const std::vector<int>& values) {
    std::string out;
    for (int v : values) out += {static_cast<char>(v >> 8), static_cast<char>(v & 0xff)};
    return out;
  };
  const Texture grey = DecodeTexture(
      "P5\n3 2\n65535\n" + be16({0, 0x4040, 0x8080, 0xc0c0, 0xffff, 0x2020}), "g.pgm", "here");
  ASSERT_EQ(grey.width, 3);
  ASSERT_EQ(grey.height, 2);
  EXPECT_TRUE(grey.grey_alpha);
  EXPECT_EQ(grey.rgba, (std::vector<uint8_t>{0,    0,    0,    255, 0x40, 0x40, 0x40, 255,
                                             0x80, 0x80, 0x80, 255, 0xc0, 0xc0, 0xc0, 255,
                                             0xff, 0xff, 0xff, 255, 0x20, 0x20, 0x20, 255}));
  // maxval 1000: 500 is mid-grey, a sample above maxval counts as maxval.
  const Texture rgb =
      DecodeTexture("P6 2 1 1000\n" + be16({0, 1000, 500, 2000, 4, 996}), "c.ppm", "here");
  ASSERT_EQ(rgb.width, 2);
  EXPECT_TRUE(rgb.grey_alpha);
  EXPECT_EQ(rgb.rgba, (std::vector<uint8_t>{0, 255, 128, 255, 255, 1, 254, 255}));
}

// 8-bit PGM and PPM, comments in the header, a maxval other than 255.
TEST(Texture, PortableMapsDecode) {
  EXPECT_EQ(DecodeTexture("P5 2 1 255\n\x07\xf9", "g.pgm", "here").rgba,
            (std::vector<uint8_t>{7, 7, 7, 255, 0xf9, 0xf9, 0xf9, 255}));
  EXPECT_EQ(DecodeTexture("P6\n# by hand\n1 # one\n1\n255\r\x07\x08\x09", "c.ppm", "here").rgba,
            (std::vector<uint8_t>{7, 8, 9, 255}));
  EXPECT_EQ(DecodeTexture(std::string("P5 3 1 15\n\x00\x0f\x07", 13), "g.pgm", "here").rgba,
            (std::vector<uint8_t>{0, 0, 0, 255, 255, 255, 255, 255, 119, 119, 119, 255}));
}

// A file cut off is refused, not decoded with whatever memory held (as stb_image 2.27 did);
// so are a number too long for an int (undefined behaviour in stb_image) and other bad headers.
TEST(Texture, RefusesBadPortableMaps) {
  auto error = [](const std::string& bytes) {
    try {
      DecodeTexture(bytes, "t.ppm", "a.mtl:3");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("P6 2 2 255\n" + std::string(11, 'x')),
            "a.mtl:3: texture 't.ppm': cannot decode: the file is cut off (11 of the 12 bytes of "
            "its texels)");
  EXPECT_EQ(error("P5 2 2 65535\n" + std::string(7, 'x')),
            "a.mtl:3: texture 't.ppm': cannot decode: the file is cut off (7 of the 8 bytes of "
            "its texels)");
  EXPECT_EQ(error("P6 99999999999999999999 1 255\n"),
            "a.mtl:3: texture 't.ppm' is 2147483648x1: too large (at most 67108864 texels)");
  EXPECT_EQ(error("P6 9000 9000 255\n"),
            "a.mtl:3: texture 't.ppm' is 9000x9000: too large (at most 67108864 texels)");
  EXPECT_EQ(error("P6 0 1 255\n"),
            "a.mtl:3: texture 't.ppm': cannot decode: the image is 0x1 texels");
  EXPECT_EQ(error("P5 1 1 0\n\x01"),
            "a.mtl:3: texture 't.ppm': cannot decode: maxval 0: must be 1 to 65535");
  EXPECT_EQ(error("P5 1 1 70000\n\x01\x01"),
            "a.mtl:3: texture 't.ppm': cannot decode: maxval 70000: must be 1 to 65535");
  EXPECT_EQ(error("P5 1 1 255"), "a.mtl:3: texture 't.ppm': cannot decode: a bad header");
  EXPECT_EQ(error("P5 1 # 1 255\n\x01"),
            "a.mtl:3: texture 't.ppm': cannot decode: a bad header: no height");
  EXPECT_EQ(error("P3\n1 1\n255\n1 2 3\n"),
            "a.mtl:3: texture 't.ppm': cannot decode: ASCII PPM (P3) is not read; convert it to "
            "binary (P6)");
  EXPECT_EQ(error("P4\n1 1\n\x01"),
            "a.mtl:3: texture 't.ppm': cannot decode: a Netpbm P4 file; only binary PGM (P5) and "
            "PPM (P6) are read");
}

std::string Jpeg(int w, int h, const std::vector<uint8_t>& rgb) {
  std::string out;
  stbi_write_jpg_to_func(
      [](void* context, void* data, int size) {
        static_cast<std::string*>(context)->append(static_cast<const char*>(data),
                                                   static_cast<size_t>(size));
      },
      &out, w, h, 3, rgb.data(), 90);
  return out;
}

// A JPEG Huffman table of more than 256 codes, which stb_image 2.27 writes past its arrays
// (found by fuzz/fuzz_texture), is refused before stb reads it: in the header, or between
// scans. The same bytes inside another segment are no table.
TEST(Texture, RefusesJpegHuffmanTablesTooLarge) {
  const std::string kRefused =
      "a.mtl:3: texture 't.png': cannot decode: a JPEG Huffman table of more than 256 codes";
  EXPECT_EQ(ErrorOf(std::string("\xff\xd8\xff\xc4\x00\x10\x00\xd9\xd9", 9)), kRefused);
  const std::string jpeg = Jpeg(8, 8, std::vector<uint8_t>(8 * 8 * 3, 200));
  ASSERT_EQ(jpeg.substr(jpeg.size() - 2), "\xff\xd9");
  EXPECT_EQ(DecodeTexture(jpeg, "t.jpg", "here").width, 8);
  const std::string table = std::string("\xff\xc4\x00\x13\x10\xff\xff", 7) + std::string(14, '\0');
  EXPECT_EQ(ErrorOf(jpeg.substr(0, jpeg.size() - 2) + table + "\xff\xd9"), kRefused);
  EXPECT_EQ(ErrorOf(jpeg.substr(0, 2) + table + jpeg.substr(2)), kRefused);
  const std::string app1 = std::string("\xff\xe1\x00\x17", 4) + table;
  const Texture t = DecodeTexture(jpeg.substr(0, 2) + app1 + jpeg.substr(2), "t.jpg", "here");
  EXPECT_EQ(t.width, 8);
  EXPECT_EQ(t.rgba, DecodeTexture(jpeg, "t.jpg", "here").rgba);
}

// `jpeg` without its header's segments of marker `code` (those before the first scan).
std::string WithoutSegments(const std::string& jpeg, uint8_t code) {
  std::string out = jpeg.substr(0, 2);
  size_t at = 2;
  while (at + 4 <= jpeg.size() && static_cast<uint8_t>(jpeg[at + 1]) != 0xda) {
    const size_t length =
        static_cast<uint8_t>(jpeg[at + 2]) << 8 | static_cast<uint8_t>(jpeg[at + 3]);
    if (static_cast<uint8_t>(jpeg[at + 1]) != code) out += jpeg.substr(at, 2 + length);
    at += 2 + length;
  }
  return out + jpeg.substr(at);
}

// A scan that decodes with a Huffman table, or a component whose quantisation table, no
// segment before it defined is refused: stb_image 2.27 read those tables from memory never
// written, out of bounds (found by fuzz/fuzz_texture). A progressive DC scan may name an AC
// table defined only later: it does not use it.
TEST(Texture, RefusesJpegTablesNotDefined) {
  const std::string jpeg = Jpeg(8, 8, std::vector<uint8_t>(8 * 8 * 3, 100));
  const std::string no_huffman = WithoutSegments(jpeg, 0xc4);
  ASSERT_LT(no_huffman.size(), jpeg.size());
  EXPECT_EQ(ErrorOf(no_huffman),
            "a.mtl:3: texture 't.png': cannot decode: a JPEG scan uses a Huffman table that no "
            "segment before it defined");
  const std::string no_quant = WithoutSegments(jpeg, 0xdb);
  ASSERT_LT(no_quant.size(), jpeg.size());
  EXPECT_EQ(ErrorOf(no_quant),
            "a.mtl:3: texture 't.png': cannot decode: a JPEG component's quantisation table is "
            "not defined before its scan");
  // cjpeg -progressive's output (fuzz_texture's seed): its first, DC, scan names AC table 0,
  // whose DHT comes after it.
  std::ifstream file(std::string(ROWTRACE_SOURCE_DIR) + "/fuzz/seeds/texture/progressive.jpg",
                     std::ios::binary);
  const std::string progressive{std::istreambuf_iterator<char>(file), {}};
  ASSERT_FALSE(progressive.empty());
  EXPECT_EQ(DecodeTexture(progressive, "p.jpg", "here").width, 16);
}

// A PNG chunk longer than the rest of the file is refused before stb_image 2.27 grows a
// buffer to its length (2 GiB for this one: out of memory in fuzz/fuzz_texture). Bytes after
// IEND are not read.
TEST(Texture, RefusesPngChunksPastTheEnd) {
  const std::string png = Png(2, 2, 3, std::vector<uint8_t>(12, 7));
  const size_t idat = png.find("IDAT") - 4;
  ASSERT_LT(idat, png.size());
  std::string cut = png;
  cut.replace(idat, 4, std::string("\x7f\xff\xff\x00", 4));
  EXPECT_EQ(ErrorOf(cut),
            "a.mtl:3: texture 't.png': cannot decode: the file is cut off (a PNG chunk runs past "
            "its end)");
  EXPECT_EQ(ErrorOf(png.substr(0, png.size() - 17)),  // IEND, the CRC, a byte of IDAT
            "a.mtl:3: texture 't.png': cannot decode: the file is cut off (a PNG chunk runs past "
            "its end)");
  EXPECT_EQ(DecodeTexture(png + std::string("\0\0\0\x40junk", 8), "t.png", "here").rgba,
            DecodeTexture(png, "t.png", "here").rgba);
}

// An uncompressed TGA cut off is refused: stb_image 2.27 left its missing rows as malloc
// gave them. RLE and colour-mapped files read a missing byte as 0.
TEST(Texture, RefusesTgaCutOff) {
  auto header = [](int type, int bits) {
    std::string h(18, '\0');
    h[2] = static_cast<char>(type);
    h[12] = h[14] = 2;  // 2x2
    h[16] = static_cast<char>(bits);
    return h;
  };
  const std::string rgb = header(2, 24) + std::string(12, '\x40');
  EXPECT_EQ(DecodeTexture(rgb, "t.tga", "here").rgba.size(), 16u);
  EXPECT_EQ(ErrorOf(rgb.substr(0, rgb.size() - 1)),
            "a.mtl:3: texture 't.png': cannot decode: the file is cut off (11 of the 12 bytes of "
            "its texels)");
  EXPECT_EQ(ErrorOf(header(3, 16) + std::string(5, '\x40')),
            "a.mtl:3: texture 't.png': cannot decode: the file is cut off (5 of the 8 bytes of "
            "its texels)");
  // A run of four, blue 1, green 2 and red cut off.
  const Texture rle = DecodeTexture(header(10, 24) + "\x83\x01\x02", "t.tga", "here");
  EXPECT_EQ(rle.rgba,
            (std::vector<uint8_t>{0, 2, 1, 255, 0, 2, 1, 255, 0, 2, 1, 255, 0, 2, 1, 255}));
}

}  // namespace
}  // namespace rowtrace
