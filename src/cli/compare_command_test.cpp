#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "image/image_io.h"

namespace rowtrace {
namespace {

class Compare : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("rowtrace_compare_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    Image a(20, 16), b(20, 16), c(21, 16);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 20; ++x) {
        a.at(x, y) = RGB(DecodeDisplay8(static_cast<uint8_t>(10 * x)), DecodeDisplay8(100),
                         DecodeDisplay8(static_cast<uint8_t>(12 * y)));
        b.at(x, y) = RGB(DecodeDisplay8(static_cast<uint8_t>(10 * x + 2)), DecodeDisplay8(102),
                         DecodeDisplay8(static_cast<uint8_t>(12 * y + 2)));
      }
    WriteImage(Path("a.png"), a);
    WriteImage(Path("b.png"), b);
    WriteImage(Path("c.png"), c);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& name) const { return (dir_ / name).string(); }
  int Run(const std::string& args) {
    const std::string cmd =
        std::string(ROWTRACE_BINARY) + " compare " + args + " > " + Path("out.txt") + " 2>&1";
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  std::filesystem::path dir_;
};

TEST_F(Compare, ExitCodes) {
  EXPECT_EQ(Run(Path("a.png") + " " + Path("a.png")), 0);
  EXPECT_EQ(Run(Path("a.png") + " " + Path("b.png")), 0);
  // Every channel off by 2: PSNR = 20 log10(255 / 2) = 42.11 dB.
  EXPECT_EQ(Run(Path("a.png") + " " + Path("b.png") + " --min-psnr 42"), 0);
  EXPECT_EQ(Run(Path("a.png") + " " + Path("b.png") + " --min-psnr 42.2"), 1);
  EXPECT_EQ(Run(Path("a.png") + " " + Path("b.png") + " --min-ssim 0.99999"), 1);
  EXPECT_EQ(Run(Path("a.png") + " " + Path("a.png") + " --min-psnr 200 --min-ssim 1"), 0);
  EXPECT_EQ(Run(Path("a.png") + " " + Path("c.png")), 2);
  EXPECT_EQ(Run(Path("a.png") + " " + Path("missing.png")), 2);
  EXPECT_EQ(Run(Path("a.png")), 2);
}

TEST_F(Compare, JsonAndDiffImage) {
  ASSERT_EQ(Run(Path("a.png") + " " + Path("b.png") + " --json --diff " + Path("d.png")), 0);
  std::ifstream in(Path("out.txt"));
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"psnr\": 42.11"), std::string::npos) << text;
  EXPECT_NE(text.find("\"max_difference\": 2"), std::string::npos) << text;
  EXPECT_NE(text.find("\"pass\": true"), std::string::npos) << text;
  const Image d = ReadImage(Path("d.png"));
  EXPECT_EQ(ToDisplay8(d.at(3, 3)).g, 16);
}

}  // namespace
}  // namespace rowtrace
