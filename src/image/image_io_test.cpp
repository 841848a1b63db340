#include "image/image_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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
    for (size_t i = 0; i < img.pixels().size(); ++i) EXPECT_EQ(back.pixels()[i], img.pixels()[i]) << name << " " << i;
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

}  // namespace
}  // namespace rowtrace
