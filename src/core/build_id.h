// Which build of rowtrace is running: journals record it, so that a render resumed by
// another build (whose images may differ) starts afresh instead of mixing the two.
#pragma once

#include <string>

namespace rowtrace {

// The running executable's GNU build ID (the linker's hash of what it linked) in hex, or
// where it has none the FNV-1a hash of its bytes; "unknown" where neither can be read.
// Worked out once.
const std::string& BuildId();

}  // namespace rowtrace
