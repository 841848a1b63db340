#include "cli/tachyon_options.h"

#include <gtest/gtest.h>

#include "core/error.h"

namespace rowtrace {
namespace {

using Args = std::vector<std::string>;

TEST(TachyonOptions, BecomeRowtracesOwn) {
  EXPECT_EQ(TranslateTachyonOptions({"render", "dna.dat", "-res", "640", "480", "-o", "d.ppm"}),
            (Args{"render", "dna.dat", "--size", "640x480", "-o", "d.ppm"}));
  EXPECT_EQ(TranslateTachyonOptions({"render", "-numthreads", "4", "-RayDepth", "8", "-nosave"}),
            (Args{"render", "--threads", "4", "--depth", "8", "--no-image"}));
  EXPECT_EQ(TranslateTachyonOptions({"render", "-format", "PPM"}),
            (Args{"render", "--format", "ppm"}));
  // Tachyon's -aasamples counts samples past the first: N + 1, on the smallest square grid.
  EXPECT_EQ(TranslateTachyonOptions({"-aasamples", "0"}), (Args{"--aa", "1"}));
  EXPECT_EQ(TranslateTachyonOptions({"-aasamples", "3"}), (Args{"--aa", "4"}));
  EXPECT_EQ(TranslateTachyonOptions({"-aasamples", "4"}), (Args{"--aa", "9"}));
  // rowtrace's own options, short and long, and negative numbers pass as they are.
  const Args own{"render", "-q", "--size", "8x8", "--seed", "-3", "-o", "x.png"};
  EXPECT_EQ(TranslateTachyonOptions(own), own);
}

TEST(TachyonOptions, WrongOrUnmatchedOnesNameWhatToUse) {
  auto message = [](const Args& args) {
    try {
      TranslateTachyonOptions(args);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({"-res", "640"}),
            "-res: takes WIDTH HEIGHT, whole numbers of at least 1 (rowtrace: --size WxH)");
  EXPECT_EQ(message({"-res", "640", "-o", "x.png"}),
            "-res: takes WIDTH HEIGHT, whole numbers of at least 1, not '-o' (rowtrace: --size "
            "WxH)");
  EXPECT_NE(message({"-numthreads", "0"}).find("--threads"), std::string::npos);
  EXPECT_NE(message({"-format", "TGA"}).find("png, ppm, pfm or exr"), std::string::npos);
  EXPECT_NE(message({"-mediumshade"}).find("SHADER_MODE"), std::string::npos);
  EXPECT_NE(message({"-camfile", "dna.cam"}).find("JSON animation"), std::string::npos);
}

}  // namespace
}  // namespace rowtrace
