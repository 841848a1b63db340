#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "core/check.h"
#include "core/color.h"
#include "core/error.h"
#include "core/hash_rng.h"
#include "core/interrupt_cleanup.h"
#include "core/progress.h"
#include "core/sobol.h"
#include "core/text.h"
#include "core/vec.h"

namespace rowtrace {
namespace {

TEST(Vec3f, Basics) {
  const Vec3f a(1, 2, 3), b(4, -5, 6);
  EXPECT_EQ(a + b, Vec3f(5, -3, 9));
  EXPECT_EQ(a - b, Vec3f(-3, 7, -3));
  EXPECT_EQ(a * 2.0f, Vec3f(2, 4, 6));
  EXPECT_FLOAT_EQ(Dot(a, b), 4 - 10 + 18);
  EXPECT_EQ(Cross(Vec3f(1, 0, 0), Vec3f(0, 1, 0)), Vec3f(0, 0, 1));
  EXPECT_FLOAT_EQ(Length(Normalize(b)), 1.0f);
}

TEST(Vec3f, LengthAndNormalizeHoldAtAnyFiniteScale) {
  // Ordinary vectors keep the plain float arithmetic, bit for bit.
  for (const Vec3f v : {Vec3f(3, 4, 12), Vec3f(-0.1f, 2e-3f, 7), Vec3f(1e9f, -2e9f, 5)}) {
    EXPECT_EQ(Length(v), std::sqrt(Dot(v, v)));
    EXPECT_EQ(Normalize(v), v / std::sqrt(Dot(v, v)));
  }
  // Squares past a float's range (a triangle's normal with edges of 1e10 is 1e20 long),
  // and below its normal range.
  for (const float k : {1e20f, 1e30f, 3e38f, 1e-20f, 1e-30f, 1e-36f}) {
    const Vec3f v = Vec3f(3, 4, 12) * (k / 13);
    EXPECT_NEAR(Length(v) / k, 1.0, 1e-5) << k;
    const Vec3f n = Normalize(v);
    EXPECT_NEAR(n.x, 3.0 / 13, 1e-6) << k;
    EXPECT_NEAR(n.y, 4.0 / 13, 1e-6) << k;
    EXPECT_NEAR(n.z, 12.0 / 13, 1e-6) << k;
  }
}

TEST(Refraction, SnellsLaw) {
  // 45 degrees into glass (n = 1.5): sin(t) = sin(45) / 1.5.
  const Vec3f d = Normalize(Vec3f(1, -1, 0));
  Vec3f t;
  ASSERT_TRUE(Refract(d, Vec3f(0, 1, 0), 1.0f / 1.5f, &t));
  EXPECT_NEAR(Length(t), 1.0f, 1e-6f);
  EXPECT_NEAR(t.x, std::sin(kPi / 4) / 1.5f, 1e-6f);
  EXPECT_LT(t.y, 0);
}

TEST(Refraction, TotalInternalReflection) {
  // From glass to air beyond the critical angle (41.8 degrees) nothing is transmitted.
  const Vec3f d = Normalize(Vec3f(std::sin(0.8f), -std::cos(0.8f), 0));  // 45.8 degrees
  Vec3f t;
  EXPECT_FALSE(Refract(d, Vec3f(0, 1, 0), 1.5f, &t));
  EXPECT_FLOAT_EQ(FresnelDielectric(std::cos(0.8f), 1.5f, 1.0f), 1.0f);
  const Vec3f d2 = Normalize(Vec3f(std::sin(0.7f), -std::cos(0.7f), 0));  // 40.1 degrees
  EXPECT_TRUE(Refract(d2, Vec3f(0, 1, 0), 1.5f, &t));
}

TEST(Fresnel, NormalIncidenceAndEnergy) {
  // ((n1 - n2) / (n1 + n2))^2 = 0.04 for air to glass, the same in both directions.
  EXPECT_NEAR(FresnelDielectric(1.0f, 1.0f, 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(FresnelDielectric(1.0f, 1.5f, 1.0f), 0.04f, 1e-6f);
  for (float c = 0.05f; c <= 1.0f; c += 0.05f) {
    const float f = FresnelDielectric(c, 1.0f, 1.5f);
    EXPECT_GE(f, 0.0f);
    EXPECT_LE(f, 1.0f);
  }
  // Grazing incidence reflects (almost) everything.
  EXPECT_GT(FresnelDielectric(0.001f, 1.0f, 1.5f), 0.98f);
}

TEST(Display8, RoundTripsEveryCode) {
  for (int i = 0; i < 256; ++i)
    EXPECT_EQ(EncodeDisplay8(DecodeDisplay8(static_cast<uint8_t>(i))), i);
  EXPECT_EQ(EncodeDisplay8(-1.0f), 0);
  EXPECT_EQ(EncodeDisplay8(NAN), 0);
  EXPECT_EQ(EncodeDisplay8(7.0f), 255);
  EXPECT_EQ(EncodeDisplay8(0.5f), static_cast<int>(std::lround(LinearToSrgb(0.5f) * 255)));
}

TEST(Display8, AgreesWithTheThresholdsEverywhere) {
  // The code of a value is the number of decision thresholds at or below it. Check the
  // table-driven encoder against that on a dense sweep and on each threshold's neighbours,
  // where an off-by-one would show.
  std::vector<float> thresholds;
  for (int i = 0; i < 255; ++i) thresholds.push_back(SrgbToLinear((i + 0.5f) / 255.0f));
  auto reference = [&](float v) {
    return static_cast<int>(std::upper_bound(thresholds.begin(), thresholds.end(), v) -
                            thresholds.begin());
  };
  std::vector<float> values;
  for (int i = 0; i <= 1 << 20; ++i) values.push_back(1.05f * static_cast<float>(i) / (1 << 20));
  for (float t : thresholds) {
    values.push_back(t);
    values.push_back(std::nextafter(t, 0.0f));
    values.push_back(std::nextafter(t, 2.0f));
  }
  int wrong = 0;
  for (float v : values) wrong += EncodeDisplay8(v) != reference(v);
  EXPECT_EQ(wrong, 0);
}

TEST(HashRng, DependsOnEveryCoordinate) {
  const uint64_t h = HashCoords(3, 4, 5, 6, 0);
  EXPECT_EQ(h, HashCoords(3, 4, 5, 6, 0));
  EXPECT_NE(h, HashCoords(4, 4, 5, 6, 0));
  EXPECT_NE(h, HashCoords(3, 5, 5, 6, 0));
  EXPECT_NE(h, HashCoords(3, 4, 6, 6, 0));
  EXPECT_NE(h, HashCoords(3, 4, 5, 7, 0));
  EXPECT_NE(h, HashCoords(3, 4, 5, 6, 1));
}

TEST(HashRng, UniformOverManyCounters) {
  int bins[10] = {};
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const float u = HashToUnitFloat(HashCoords(static_cast<uint32_t>(i), 0, 0, 0, 0));
    ASSERT_GE(u, 0.0f);
    ASSERT_LT(u, 1.0f);
    ++bins[static_cast<int>(u * 10)];
  }
  for (int b : bins) EXPECT_NEAR(b, n / 10, n / 100);  // within 10 % of the expectation
}

TEST(StratifiedSample, OneSamplePerCell) {
  for (uint32_t grid : {2u, 3u, 4u}) {
    std::set<std::pair<int, int>> cells;
    for (uint32_t s = 0; s < grid * grid; ++s) {
      const SampleOffset o = StratifiedSample(17, 29, s, grid, 42);
      ASSERT_GE(o.dx, 0.0f);
      ASSERT_LT(o.dx, 1.0f);
      cells.insert({static_cast<int>(o.dx * grid), static_cast<int>(o.dy * grid)});
    }
    EXPECT_EQ(cells.size(), grid * grid) << "grid " << grid;
  }
  const SampleOffset c = StratifiedSample(1, 2, 0, 1, 7);
  EXPECT_EQ(c.dx, 0.5f);
  EXPECT_EQ(c.dy, 0.5f);
}

TEST(Progress, FormatShowsRowsRateAndEta) {
  const std::string line = Progress::Format("render", 150, 600, 3000000, 2.0, 20);
  EXPECT_NE(line.find("150/600 rows"), std::string::npos) << line;
  EXPECT_NE(line.find("1.50 Mrays/s"), std::string::npos) << line;
  EXPECT_NE(line.find("ETA 6.0s"), std::string::npos) << line;
  EXPECT_NE(line.find("[#####               ]"), std::string::npos) << line;
  EXPECT_EQ(Progress::Format("render", 600, 600, 0, 1.0, 0).find("ETA"), std::string::npos);
}

TEST(Quoted, KeepsTextEscapesBytesAndCutsLongInput) {
  EXPECT_EQ(Quoted("sphere"), "'sphere'");
  EXPECT_EQ(Quoted("caf\xc3\xa9"), "'caf\xc3\xa9'");                  // well-formed UTF-8 stays
  EXPECT_EQ(Quoted("a\nb\x7f\xff\xc3"), "'a\\x0ab\\x7f\\xff\\xc3'");  // control, DEL, broken UTF-8
  const auto quote = [](size_t xs, const char* tail) {
    return std::string("'").append(xs, 'x').append(tail);
  };
  EXPECT_EQ(Quoted(std::string(61, 'x')), quote(60, "...'"));
  EXPECT_EQ(Quoted(std::string(60, 'x')), quote(60, "'"));
  // A two-byte character that would straddle the limit is left out whole.
  EXPECT_EQ(Quoted(std::string(59, 'x').append("\xc3\xa9")), quote(59, "...'"));
}

TEST(LoadProgress, FormatShowsPercentAndMegabytes) {
  EXPECT_EQ(LoadProgress::Format("loading big.obj", 69'000'000, 113'000'000),
            "loading big.obj: 61 % (69 of 113 MB)");
  EXPECT_EQ(LoadProgress::Format("loading big.obj", 200, 100),
            "loading big.obj: 100 % (0 of 0 MB)");
  EXPECT_EQ(LoadProgress::Format("building the BVH", 5, 0), "building the BVH");
}

TEST(LoadProgress, LoadersFindTheOneInEffect) {
  EXPECT_EQ(LoadProgress::Active(), nullptr);
  EXPECT_FALSE(LoadProgress::Reporter());
  {
    LoadProgress progress(false);
    EXPECT_EQ(LoadProgress::Active(), &progress);
    ASSERT_TRUE(LoadProgress::Reporter());
  }
  EXPECT_EQ(LoadProgress::Active(), nullptr);
}

// A child process guards two files, lets one guard go, and is ended by SIGTERM: the
// guarded file is gone, the released one stays, and the child died of the signal.
TEST(InterruptCleanup, RemovesGuardedFilesAndEndsByTheSignal) {
  const std::string dir = testing::TempDir();
  const std::string guarded = dir + "/rowtrace-guarded-" + std::to_string(::getpid());
  const std::string released = guarded + "-released";
  for (const std::string& f : {guarded, released}) {
    FILE* out = std::fopen(f.c_str(), "w");
    ASSERT_NE(out, nullptr);
    std::fclose(out);
  }
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    InstallInterruptCleanup();
    RemovedIfInterrupted keep(guarded);
    { RemovedIfInterrupted let_go(released); }
    std::raise(SIGTERM);
    ::_exit(0);  // not reached: the signal ends the process
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM) << "status " << status;
  EXPECT_NE(::access(guarded.c_str(), F_OK), 0) << "the guarded file is still there";
  EXPECT_EQ(::access(released.c_str(), F_OK), 0) << "the released file was removed";
  std::remove(released.c_str());
  std::remove(guarded.c_str());
}

// What sh receives is the word itself, whatever quotes and blanks it holds.
TEST(ShellQuoted, ShGetsTheWordBack) {
  const std::string word = "it's a \"file\" $HOME `x` \\ *";
  FILE* sh = ::popen(("printf %s " + ShellQuoted(word)).c_str(), "r");
  ASSERT_NE(sh, nullptr);
  char buf[256] = {};
  const size_t n = std::fread(buf, 1, sizeof buf - 1, sh);
  ::pclose(sh);
  EXPECT_EQ(std::string(buf, n), word);
}

TEST(FirstLineOf, SkipsBlankLinesAndTrailingBlanks) {
  const std::string path =
      testing::TempDir() + "/rowtrace-first-line-" + std::to_string(::getpid());
  FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fputs("\n  \t\r\n[libx264 @ 0x1] bad size \r\nlater\n", f);
  std::fclose(f);
  EXPECT_EQ(FirstLineOf(path), "[libx264 @ 0x1] bad size");
  std::remove(path.c_str());
  EXPECT_EQ(FirstLineOf(path), "");
}

}  // namespace
}  // namespace rowtrace

namespace rowtrace {
namespace {

// Any 2^k first points of a scrambled Sobol sequence are a (0, k, 2)-net: each of the 2^k
// boxes of any shape 2^-a by 2^-(k-a) holds one of them, whatever the seed.
TEST(ScrambledSobol, EveryPowerOfTwoPrefixIsANet) {
  for (uint64_t seed : {0ull, 1ull, 0x1234567890abcdefull}) {
    for (int k : {2, 5, 8}) {
      const uint32_t n = 1u << k;
      for (int a = 0; a <= k; ++a) {
        std::vector<int> boxes(n, 0);
        for (uint32_t i = 0; i < n; ++i) {
          const UnitPoint2 p = ScrambledSobol2D(seed, i);
          ASSERT_GE(p.u, 0.0f);
          ASSERT_LT(p.u, 1.0f);
          const uint32_t bx = static_cast<uint32_t>(p.u * static_cast<float>(1u << a));
          const uint32_t by = static_cast<uint32_t>(p.v * static_cast<float>(1u << (k - a)));
          ++boxes[(bx << (k - a)) | by];
        }
        for (uint32_t b = 0; b < n; ++b)
          ASSERT_EQ(boxes[b], 1) << "seed " << seed << ", 2^" << k << " points, box " << b;
      }
    }
  }
}

TEST(ScrambledSobol, SeedsGiveOtherPoints) {
  int same = 0;
  for (uint32_t i = 0; i < 64; ++i) {
    const UnitPoint2 p = ScrambledSobol2D(1, i), q = ScrambledSobol2D(2, i);
    same += p.u == q.u && p.v == q.v;
  }
  EXPECT_LT(same, 2);
  EXPECT_EQ(SobolDimension1(0), 0u);
  EXPECT_EQ(SobolDimension1(1), 1u << 31);
  EXPECT_EQ(ReverseBits32(1), 1u << 31);
  EXPECT_EQ(OwenScramble(0, 0) >> 31, OwenScramble(1u << 30, 0) >> 31);  // the top bit's flip
}

}  // namespace
}  // namespace rowtrace

namespace rowtrace {
namespace {

TEST(CheckDeathTest, AFailedCheckNamesItsPlaceAndValuesAndAborts) {
  const int batch = 65;
  EXPECT_DEATH(CHECK_LE(batch, 64),
               "internal error: .*core_test.cpp:[0-9]+: check failed: "
               "batch <= 64 \\(65 vs 64\\)");
  EXPECT_DEATH(CHECK(batch == 1), "check failed: batch == 1");
  CHECK_LE(64, 64);  // holds: nothing happens
#ifdef ROWTRACE_DCHECKS
  EXPECT_DEATH(DCHECK_LT(1.5, 0.5), "1.5 vs 0.5");
#else
  DCHECK_LT(1.5, 0.5);  // compiled out
#endif
}

}  // namespace
}  // namespace rowtrace
