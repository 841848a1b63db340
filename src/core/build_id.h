// Which build of rowtrace is running: journals record it, so that a render resumed by
// another build (whose images may differ) starts afresh instead of mixing the two.
#pragma once

#include <string>

namespace rowtrace {

// The FNV-1a hash of the running executable's bytes, as 16 hex digits; "unknown" where the
// executable cannot be read. Worked out once.
const std::string& BuildId();

}  // namespace rowtrace
