// The instruction set rowtrace's own vector code (the flat intersector's kernels) runs in,
// and that Embree is told to use: chosen once at start-up from CPUID, or forced by
// ROWTRACE_ISA. Everything outside those kernels is built for baseline x86-64.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace rowtrace {

// In rising order: a CPU that runs one runs those below it. The names are Embree's.
enum class Isa { kSse42 = 0, kAvx2 = 1, kAvx512 = 2 };
constexpr Isa kAllIsas[] = {Isa::kSse42, Isa::kAvx2, Isa::kAvx512};

// Which of the ISA levels a CPU (and its operating system) runs: x86-64-v2, -v3 and -v4,
// the levels the kernels are compiled for.
struct CpuFeatures {
  bool sse42 = false;
  bool avx2 = false;    // with FMA, BMI1/2, F16C, MOVBE, LZCNT
  bool avx512 = false;  // F, BW, CD, DQ, VL
  bool Has(Isa isa) const;
};
CpuFeatures DetectCpuFeatures();  // this CPU, by __builtin_cpu_supports

const char* IsaName(Isa isa);  // "sse4.2", "avx2", "avx512"
std::optional<Isa> ParseIsa(std::string_view name);
// The ISAs `cpu` runs, as "sse4.2, avx2"; empty for none.
std::string RunnableIsas(const CpuFeatures& cpu);
// The highest ISA `cpu` runs; none when it lacks even SSE4.2.
std::optional<Isa> BestIsa(const CpuFeatures& cpu);

// The ISA to run with: `forced` (ROWTRACE_ISA's value; null or empty when unset) or the best
// `cpu` runs. Throws UsageError (exit 2) with one line for an unknown name or an ISA the
// CPU lacks, so that no kernel ever meets an instruction the CPU cannot run.
Isa ChooseIsa(const char* forced, const CpuFeatures& cpu);

// The ISA of this process: ChooseIsa(getenv("ROWTRACE_ISA"), this CPU) at first use, until
// UseIsa (an MPI job pins the lowest of its ranks'). Accel reads it when it is built.
Isa ActiveIsa();
void UseIsa(Isa isa);
// Whether ActiveIsa came from ROWTRACE_ISA rather than from CPUID alone.
bool IsaForced();

}  // namespace rowtrace
