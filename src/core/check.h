// Invariants, checked: CHECK(cond) in every build, DCHECK(cond) in Debug and sanitizer
// builds only (where ROWTRACE_DCHECKS is defined; release renders pay nothing for them).
// A failed check is a bug in rowtrace, never bad input (that is an InputError): it prints
// "rowtrace: internal error: file:line: check failed: cond (a vs b)" and aborts, so that
// a core dump or a sanitizer's trace shows where. The _LE, _LT, _EQ forms print both values.
#pragma once

#include <string>
#include <type_traits>

namespace rowtrace {

[[noreturn]] void CheckFailed(const char* file, int line, const char* condition,
                              const std::string& values);

namespace check_internal {
std::string Values(long long a, long long b);
std::string Values(unsigned long long a, unsigned long long b);
std::string Values(double a, double b);
// Unnamed: every file gets its own copy, so that none built for one ISA (render/'s per-ISA
// files) serves the others.
namespace {
template <typename A, typename B>
std::string ValuesOf(const A& a, const B& b) {
  if constexpr (std::is_floating_point_v<A> || std::is_floating_point_v<B>)
    return Values(static_cast<double>(a), static_cast<double>(b));
  else if constexpr (std::is_signed_v<A> || std::is_signed_v<B>)
    return Values(static_cast<long long>(a), static_cast<long long>(b));
  else
    return Values(static_cast<unsigned long long>(a), static_cast<unsigned long long>(b));
}
}  // namespace
}  // namespace check_internal

}  // namespace rowtrace

#define CHECK(cond) \
  ((cond) ? static_cast<void>(0) : ::rowtrace::CheckFailed(__FILE__, __LINE__, #cond, ""))

#define ROWTRACE_CHECK_OP(a, op, b)                                                      \
  do {                                                                                   \
    const auto& check_a_ = (a);                                                          \
    const auto& check_b_ = (b);                                                          \
    if (!(check_a_ op check_b_))                                                         \
      ::rowtrace::CheckFailed(__FILE__, __LINE__, #a " " #op " " #b,                     \
                              ::rowtrace::check_internal::ValuesOf(check_a_, check_b_)); \
  } while (false)
#define CHECK_EQ(a, b) ROWTRACE_CHECK_OP(a, ==, b)
#define CHECK_LE(a, b) ROWTRACE_CHECK_OP(a, <=, b)
#define CHECK_LT(a, b) ROWTRACE_CHECK_OP(a, <, b)

#ifdef ROWTRACE_DCHECKS
#define DCHECK(cond) CHECK(cond)
#define DCHECK_EQ(a, b) CHECK_EQ(a, b)
#define DCHECK_LE(a, b) CHECK_LE(a, b)
#define DCHECK_LT(a, b) CHECK_LT(a, b)
#else
#define DCHECK(cond) static_cast<void>(0)
#define DCHECK_EQ(a, b) static_cast<void>(0)
#define DCHECK_LE(a, b) static_cast<void>(0)
#define DCHECK_LT(a, b) static_cast<void>(0)
#endif
