#include "cluster/mpi_info.h"

#include <mpi.h>

namespace rowtrace {

std::string MpiLibraryVersion() {
  char version[MPI_MAX_LIBRARY_VERSION_STRING];
  int length = 0;
  MPI_Get_library_version(version, &length);
  std::string s(version, static_cast<size_t>(length));
  const size_t comma = s.find(',');  // OpenMPI appends its repository and release date
  if (comma != std::string::npos) s.resize(comma);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\0')) s.pop_back();
  return s;
}

}  // namespace rowtrace
