#include "core/check.h"

#include <cstdio>
#include <cstdlib>

#include "core/text.h"

namespace rowtrace {

void CheckFailed(const char* file, int line, const char* condition, const std::string& values) {
  std::fprintf(stderr, "rowtrace: internal error: %s:%d: check failed: %s%s%s%s\n", file, line,
               condition, values.empty() ? "" : " (", values.c_str(), values.empty() ? "" : ")");
  std::fflush(stderr);
  std::abort();
}

namespace check_internal {

std::string Values(long long a, long long b) {
  return std::to_string(a) + " vs " + std::to_string(b);
}
std::string Values(unsigned long long a, unsigned long long b) {
  return std::to_string(a) + " vs " + std::to_string(b);
}
std::string Values(double a, double b) { return FormatNumber(a) + " vs " + FormatNumber(b); }

}  // namespace check_internal
}  // namespace rowtrace
