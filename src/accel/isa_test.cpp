#include "accel/isa.h"

#include <gtest/gtest.h>

#include <string>

#include "core/error.h"

namespace rowtrace {
namespace {

CpuFeatures Cpu(bool sse42, bool avx2, bool avx512) {
  CpuFeatures cpu;
  cpu.sse42 = sse42;
  cpu.avx2 = avx2;
  cpu.avx512 = avx512;
  return cpu;
}

// The UsageError's line, or "" when `forced` is accepted.
std::string Refusal(const char* forced, const CpuFeatures& cpu) {
  try {
    ChooseIsa(forced, cpu);
  } catch (const UsageError& e) {
    EXPECT_EQ(e.exit_code(), 2);
    return e.what();
  }
  return "";
}

TEST(Isa, NamesAreEmbreesAndParseBack) {
  EXPECT_STREQ(IsaName(Isa::kSse42), "sse4.2");
  EXPECT_STREQ(IsaName(Isa::kAvx2), "avx2");
  EXPECT_STREQ(IsaName(Isa::kAvx512), "avx512");
  for (Isa isa : kAllIsas) EXPECT_EQ(ParseIsa(IsaName(isa)), isa);
  EXPECT_FALSE(ParseIsa("AVX2"));
  EXPECT_FALSE(ParseIsa("avx"));
  EXPECT_FALSE(ParseIsa(""));
}

TEST(Isa, UnforcedTakesTheBestTheCpuRuns) {
  EXPECT_EQ(ChooseIsa(nullptr, Cpu(true, false, false)), Isa::kSse42);
  EXPECT_EQ(ChooseIsa(nullptr, Cpu(true, true, false)), Isa::kAvx2);
  EXPECT_EQ(ChooseIsa("", Cpu(true, true, true)), Isa::kAvx512);
  EXPECT_FALSE(BestIsa(Cpu(false, false, false)));
  EXPECT_NE(Refusal(nullptr, Cpu(false, false, false)).find("lacks SSE4.2"), std::string::npos);
}

TEST(Isa, ForcedIsTakenWhenTheCpuRunsIt) {
  const CpuFeatures avx2_cpu = Cpu(true, true, false);
  EXPECT_EQ(ChooseIsa("sse4.2", avx2_cpu), Isa::kSse42);
  EXPECT_EQ(ChooseIsa("avx2", avx2_cpu), Isa::kAvx2);
  EXPECT_EQ(ChooseIsa("avx512", Cpu(true, true, true)), Isa::kAvx512);
}

TEST(Isa, ForcedIsRefusedWhenTheCpuLacksIt) {
  EXPECT_EQ(Refusal("avx512", Cpu(true, true, false)),
            "ROWTRACE_ISA='avx512': this CPU lacks it (it runs sse4.2, avx2)");
  EXPECT_EQ(Refusal("avx2", Cpu(true, false, false)),
            "ROWTRACE_ISA='avx2': this CPU lacks it (it runs sse4.2)");
  EXPECT_NE(Refusal("sse4.2", Cpu(false, false, false)).find("none of"), std::string::npos);
}

TEST(Isa, UnknownNamesAreRefused) {
  EXPECT_EQ(Refusal("avx3", Cpu(true, true, true)),
            "ROWTRACE_ISA='avx3': unknown ISA (sse4.2, avx2 or avx512)");
  EXPECT_NE(Refusal("AVX2", Cpu(true, true, true)), "");
}

TEST(Isa, ThisCpuRunsWhatItReports) {
  const CpuFeatures cpu = DetectCpuFeatures();
  // Each level implies the ones below it.
  EXPECT_TRUE(!cpu.avx512 || cpu.avx2);
  EXPECT_TRUE(!cpu.avx2 || cpu.sse42);
  if (cpu.sse42) {
    EXPECT_EQ(ChooseIsa(nullptr, cpu), *BestIsa(cpu));
  }
}

}  // namespace
}  // namespace rowtrace
