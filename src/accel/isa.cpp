#include "accel/isa.h"

#include <cstdlib>

#include "core/error.h"

namespace rowtrace {

bool CpuFeatures::Has(Isa isa) const {
  switch (isa) {
    case Isa::kSse42:
      return sse42;
    case Isa::kAvx2:
      return avx2;
    case Isa::kAvx512:
      return avx512;
  }
  return false;
}

CpuFeatures DetectCpuFeatures() {
  __builtin_cpu_init();
  CpuFeatures cpu;
  // libgcc's levels also check that the operating system saves the wide registers.
  cpu.sse42 = __builtin_cpu_supports("x86-64-v2");
  cpu.avx2 = cpu.sse42 && __builtin_cpu_supports("x86-64-v3");
  cpu.avx512 = cpu.avx2 && __builtin_cpu_supports("x86-64-v4");
  return cpu;
}

const char* IsaName(Isa isa) {
  switch (isa) {
    case Isa::kSse42:
      return "sse4.2";
    case Isa::kAvx2:
      return "avx2";
    case Isa::kAvx512:
      return "avx512";
  }
  return "?";
}

std::optional<Isa> ParseIsa(std::string_view name) {
  for (Isa isa : kAllIsas)
    if (name == IsaName(isa)) return isa;
  return std::nullopt;
}

std::string RunnableIsas(const CpuFeatures& cpu) {
  std::string names;
  for (Isa isa : kAllIsas)
    if (cpu.Has(isa)) names += std::string(names.empty() ? "" : ", ") + IsaName(isa);
  return names;
}

std::optional<Isa> BestIsa(const CpuFeatures& cpu) {
  std::optional<Isa> best;
  for (Isa isa : kAllIsas)
    if (cpu.Has(isa)) best = isa;
  return best;
}

Isa ChooseIsa(const char* forced, const CpuFeatures& cpu) {
  if (forced && *forced) {
    const std::optional<Isa> isa = ParseIsa(forced);
    const std::string quoted = Quoted(forced);
    if (!isa) throw UsageError("ROWTRACE_ISA=" + quoted + ": unknown ISA (sse4.2, avx2 or avx512)");
    if (!cpu.Has(*isa))
      throw UsageError("ROWTRACE_ISA=" + quoted + ": this CPU lacks it (it runs " +
                       (cpu.sse42 ? RunnableIsas(cpu) : "none of sse4.2, avx2, avx512") + ")");
    return *isa;
  }
  const std::optional<Isa> best = BestIsa(cpu);
  if (!best) throw UsageError("this CPU lacks SSE4.2, the oldest instruction set rowtrace runs");
  return *best;
}

namespace {

struct IsaState {
  Isa isa = Isa::kSse42;
  bool forced = false;
};

IsaState& State() {
  static IsaState state = [] {
    const char* forced = std::getenv("ROWTRACE_ISA");
    IsaState s;
    s.isa = ChooseIsa(forced, DetectCpuFeatures());
    s.forced = forced && *forced;
    return s;
  }();
  return state;
}

}  // namespace

Isa ActiveIsa() { return State().isa; }
void UseIsa(Isa isa) { State().isa = isa; }
bool IsaForced() { return State().forced; }

}  // namespace rowtrace
