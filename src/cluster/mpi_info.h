#pragma once

#include <string>

namespace rowtrace {

// The MPI library's own version line, read without initialising MPI.
std::string MpiLibraryVersion();

}  // namespace rowtrace
