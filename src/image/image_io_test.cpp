#include "image/image_io.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include "core/error.h"

namespace rowtrace {
namespace {

namespace fs = std::filesystem;

class ImageIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("rowtrace-imageio-" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  static Image Gradient() {
    Image img(7, 5);
    for (int y = 0; y < 5; ++y)
      for (int x = 0; x < 7; ++x) img.at(x, y) = RGB(x / 6.0f, y / 4.0f, 0.25f + 0.1f * x * y);
    return img;
  }
  fs::path dir_;
};

TEST_F(ImageIo, FloatFormatsRoundTripExactly) {
  const Image img = Gradient();
  for (const char* name : {"a.pfm", "a.exr"}) {
    WriteImage(Path(name), img);
    const Image back = ReadImage(Path(name));
    ASSERT_EQ(back.width(), 7);
    ASSERT_EQ(back.height(), 5);
    for (size_t i = 0; i < img.pixels().size(); ++i)
      EXPECT_EQ(back.pixels()[i], img.pixels()[i]) << name << " " << i;
  }
}

TEST_F(ImageIo, EightBitFormatsRoundTripTheirCodes) {
  const Image img = Gradient();
  for (const char* name : {"a.png", "a.ppm", "A.PNG"}) {
    WriteImage(Path(name), img);
    const Image back = ReadImage(Path(name));
    for (size_t i = 0; i < img.pixels().size(); ++i)
      EXPECT_EQ(ToDisplay8(back.pixels()[i]), ToDisplay8(img.pixels()[i])) << name << " " << i;
  }
}

TEST_F(ImageIo, RowZeroIsTheTop) {
  Image img(2, 2);
  img.at(0, 0) = RGB(1, 0, 0);
  WriteImage(Path("top.pfm"), img);
  WriteImage(Path("top.png"), img);
  EXPECT_EQ(ReadImage(Path("top.pfm")).at(0, 0), RGB(1, 0, 0));
  EXPECT_EQ(ToDisplay8(ReadImage(Path("top.png")).at(0, 0)), (Display8{255, 0, 0}));
}

TEST_F(ImageIo, UnknownExtensionAndMissingFolderAreUsageErrors) {
  const Image img = Gradient();
  EXPECT_THROW(WriteImage(Path("a.jpg"), img), UsageError);
  EXPECT_THROW(WriteImage(Path("a"), img), UsageError);
  EXPECT_THROW(WriteImage(Path("missing/a.png"), img), UsageError);
  EXPECT_FALSE(fs::exists(Path("a.jpg")));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(ImageIo, FailedWriteLeavesNoFileAndKeepsTheOldOne) {
  // An image of zero size cannot be encoded as PNG: the writer fails half way.
  { std::ofstream(Path("keep.png")) << "old"; }
  EXPECT_THROW(WriteImage(Path("keep.png"), Image(0, 0)), Error);
  std::ifstream in(Path("keep.png"));
  std::string contents;
  in >> contents;
  EXPECT_EQ(contents, "old");
  for (const auto& entry : fs::directory_iterator(dir_))
    EXPECT_EQ(entry.path().filename(), "keep.png") << "left behind: " << entry.path();
}

TEST_F(ImageIo, ReadingGarbageIsAnInputError) {
  { std::ofstream(Path("bad.png")) << "not a png at all"; }
  { std::ofstream(Path("bad.ppm")) << "P6\n99999999 99999999\n255\n"; }
  { std::ofstream(Path("short.ppm")) << "P6\n4 4\n255\nabc"; }
  EXPECT_THROW(ReadImage(Path("bad.png")), InputError);
  EXPECT_THROW(ReadImage(Path("bad.ppm")), InputError);
  EXPECT_THROW(ReadImage(Path("short.ppm")), InputError);
  EXPECT_THROW(ReadImage(Path("none.png")), InputError);
}

// An image with structure in both directions, so that every PNG filter gets chosen.
Image Noisy(int width, int height, uint32_t seed = 12345) {
  Image img(width, height);
  uint32_t h = seed;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      h = h * 1664525u + 1013904223u;
      const float noise = static_cast<float>(h >> 24) / 255.0f;
      img.at(x, y) = RGB(x % 17 < 9 ? 0.8f : 0.05f, (y * 0.03f) + 0.1f * noise, 0.5f * noise);
    }
  return img;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TEST_F(ImageIo, PngFromSegmentsDecodesToTheEightBitPixels) {
  for (int band_height : {1, 3}) {
    const Image img = Noisy(61, 23);
    FramePixels frame = FramePixels::FromImage(img, band_height);
    const std::string path = Path("s.png");
    WriteImage(path, frame);
    // libpng checks every chunk's CRC and zlib the stream's Adler-32.
    const Image back = ReadImage(path);
    ASSERT_EQ(back.width(), 61);
    ASSERT_EQ(back.height(), 23);
    for (size_t i = 0; i < img.pixels().size(); ++i)
      ASSERT_EQ(ToDisplay8(back.pixels()[i]), ToDisplay8(img.pixels()[i])) << "pixel " << i;
  }
}

TEST_F(ImageIo, PngBytesDoNotDependOnTheFormEachBandArrivedIn) {
  const Image img = Noisy(45, 17);
  const int band_height = 2;
  const FramePixels all_linear = FramePixels::FromImage(img, band_height);
  WriteImage(Path("linear.png"), all_linear);
  WriteImage(Path("linear.ppm"), all_linear);
  // The same frame with a third of the bands as PNG segments, a third as 8-bit rows and a
  // third linear, as a root gets it from workers on different wires.
  FramePixels mixed(img.width(), img.height(), band_height);
  mixed.Allocate(kBandLinear | kBandDisplay | kBandPng);
  for (int band = 0; band < mixed.bands(); ++band) {
    const int y0 = mixed.FirstRow(band), rows = mixed.RowsIn(band);
    const size_t n = static_cast<size_t>(rows) * img.width();
    if (band % 3 == 0) {
      std::memcpy(mixed.LinearRow(y0), img.row(y0), n * sizeof(RGB));
      mixed.forms[band] = kBandLinear;
    } else {
      EncodeDisplay8(img.row(y0), n, mixed.DisplayRow(y0));
      mixed.forms[band] = kBandDisplay;
      if (band % 3 == 2) {
        mixed.segments[band] = EncodePngSegment(mixed.DisplayRow(y0), img.width(), rows);
        mixed.forms[band] = kBandPng;  // the 8-bit rows stay unused
      }
    }
  }
  WriteImage(Path("mixed.png"), mixed);
  EXPECT_EQ(ReadBytes(Path("mixed.png")), ReadBytes(Path("linear.png")));
  // PPM needs 8-bit rows: bands held only as segments cannot give them.
  EXPECT_THROW(WriteImage(Path("mixed.ppm"), mixed), RuntimeFailure);
  for (int band = 0; band < mixed.bands(); ++band)
    if (mixed.forms[band] == kBandPng) mixed.forms[band] |= kBandDisplay;
  WriteImage(Path("mixed.ppm"), mixed);
  EXPECT_EQ(ReadBytes(Path("mixed.ppm")), ReadBytes(Path("linear.ppm")));
  // A float file needs every band linear.
  EXPECT_THROW(WriteImage(Path("mixed.exr"), mixed), RuntimeFailure);
  EXPECT_FALSE(fs::exists(Path("mixed.exr")));
}

TEST_F(ImageIo, APngSegmentIsTheSameWhateverItsThreadEncodedBefore) {
  // A thread keeps its deflate state between segments; what one segment leaves in it (its
  // window, its level) must not reach the next.
  const Image a_img = Noisy(40, 6), b_img = Noisy(40, 6, 99);
  std::vector<uint8_t> a(40 * 6 * 3), b(40 * 6 * 3);
  EncodeDisplay8(a_img.row(0), 40 * 6, a.data());
  EncodeDisplay8(b_img.row(0), 40 * 6, b.data());
  PngSegment fresh;  // from a thread that encodes nothing else
  std::thread([&] { fresh = EncodePngSegment(a.data(), 40, 6); }).join();
  EncodePngSegment(b.data(), 40, 6);
  const PngSegment after_b = EncodePngSegment(a.data(), 40, 6);
  EncodePngSegment(b.data(), 40, 6, 1);
  const PngSegment after_level1 = EncodePngSegment(a.data(), 40, 6);
  EXPECT_EQ(after_b.deflated, fresh.deflated);
  EXPECT_EQ(after_level1.deflated, fresh.deflated);
  EXPECT_EQ(after_b.crc, fresh.crc);
  EXPECT_EQ(after_b.adler, fresh.adler);
  // Level 1 makes other bytes, so the level is not stuck at the first one either.
  std::string level1;
  std::thread([&] { level1 = EncodePngSegment(a.data(), 40, 6, 1).deflated; }).join();
  EXPECT_EQ(EncodePngSegment(a.data(), 40, 6, 1).deflated, level1);
  EXPECT_NE(level1, fresh.deflated);
}

TEST_F(ImageIo, PngSegmentsJoinIntoOneValidZlibStream) {
  // Segments of one row each, made apart, must inflate as one stream to the filtered rows.
  const Image img = Noisy(33, 9);
  std::vector<PngSegment> segments;
  std::vector<const PngSegment*> order;
  std::vector<uint8_t> display(static_cast<size_t>(33) * 3);
  for (int y = 0; y < 9; ++y) {
    EncodeDisplay8(img.row(y), 33, display.data());
    segments.push_back(EncodePngSegment(display.data(), 33, 1));
  }
  std::string stream;
  for (const PngSegment& s : segments) order.push_back(&s);
  const PngStreamPieces ends = PngStreamEnds(order);
  stream = ends.head;
  for (const PngSegment& s : segments) stream += s.deflated;
  stream += ends.tail;
  std::string out(9 * (33 * 3 + 1) + 10, '\0');
  uLongf out_size = out.size();
  ASSERT_EQ(uncompress(reinterpret_cast<Bytef*>(out.data()), &out_size,
                       reinterpret_cast<const Bytef*>(stream.data()), stream.size()),
            Z_OK);
  EXPECT_EQ(out_size, 9u * (33 * 3 + 1));
  // Each segment's first row uses None or Sub, as it cannot see the row above.
  for (int y = 0; y < 9; ++y) EXPECT_LE(static_cast<uint8_t>(out[y * (33 * 3 + 1)]), 1) << y;
  // A flipped bit in a segment breaks the stream's check.
  std::string bad = stream;
  bad[ends.head.size() + 3] ^= 0x10;
  out_size = out.size();
  EXPECT_NE(uncompress(reinterpret_cast<Bytef*>(out.data()), &out_size,
                       reinterpret_cast<const Bytef*>(bad.data()), bad.size()),
            Z_OK);
}

}  // namespace
}  // namespace rowtrace
