#include "core/numbers.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>
#include <type_traits>

namespace rowtrace {
namespace {

// from_chars takes '-' but not '+'; a second sign after the first is refused by it.
template <typename T>
bool FromChars(std::string_view text, T* out) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin != end && *begin == '-') return false;
  }
  if (begin == end) return false;
  T value{};
  const auto [stop, error] = std::from_chars(begin, end, value);
  if (error != std::errc() || stop != end) return false;
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(value)) return false;
  }
  *out = value;
  return true;
}

}  // namespace

bool ParseInt(std::string_view text, int64_t* out) { return FromChars(text, out); }

bool ParseInt(std::string_view text, int* out) { return FromChars(text, out); }

bool ParseUint(std::string_view text, uint64_t* out) {
  if (!text.empty() && text[0] == '-') return false;  // from_chars would wrap it
  return FromChars(text, out);
}

bool ParseDouble(std::string_view text, double* out) { return FromChars(text, out); }

bool ParseFloat(std::string_view text, float* out) { return FromChars(text, out); }

}  // namespace rowtrace
