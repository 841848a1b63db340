#include "cluster/launch.h"

#include <cstdlib>

namespace rowtrace {

bool LaunchedByMpirun(const std::function<const char*(const char*)>& getenv) {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    const char* value = getenv(name);
    if (value != nullptr && *value != '\0') return true;
  }
  return false;
}

bool LaunchedByMpirun() {
  return LaunchedByMpirun([](const char* name) { return std::getenv(name); });
}

}  // namespace rowtrace

namespace rowtrace {

int LaunchRank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0') return std::atoi(value);
  }
  return 0;
}

}  // namespace rowtrace
