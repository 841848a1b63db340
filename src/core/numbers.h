// The one way rowtrace reads a number from text: the whole of `text` is the number, in the C
// locale, with an optional sign ('+' included) and no blanks around it. Returns false, and
// leaves `out` alone, on anything else: an empty string, trailing or leading characters, a
// value out of the type's range. The reals also take the exponent forms ("1e-3") and refuse
// nan and inf. Callers give the message, which names their option or file and line.
#pragma once

#include <cstdint>
#include <string_view>

namespace rowtrace {

bool ParseInt(std::string_view text, int64_t* out);
bool ParseInt(std::string_view text, int* out);
bool ParseUint(std::string_view text, uint64_t* out);
bool ParseDouble(std::string_view text, double* out);
bool ParseFloat(std::string_view text, float* out);

}  // namespace rowtrace
