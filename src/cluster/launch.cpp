#include "cluster/launch.h"

#include <algorithm>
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

int LaunchedProcesses(const std::function<const char*(const char*)>& getenv) {
  int most = 1;
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"}) {
    const char* value = getenv(name);
    if (value != nullptr && *value != '\0') most = std::max(most, std::atoi(value));
  }
  return most;
}

std::string LaunchProblem(const std::function<const char*(const char*)>& getenv, int world) {
  auto set = [&](const char* name) {
    const char* v = getenv(name);
    return v != nullptr && *v != '\0';
  };
  const int launched = LaunchedProcesses(getenv);
  const std::string n = std::to_string(launched);
  if (world == 0) {  // before MPI starts
    if (set("SLURM_STEP_NUM_TASKS") && !LaunchedByMpirun(getenv) && launched > 1)
      return "srun started " + n +
             " copies of rowtrace that cannot reach each other (no MPI process manager), "
             "so each would render the whole image alone; run srun --mpi=pmix -n " +
             n + " ..., or mpirun -np " + n + " ... inside the allocation";
    // srun --mpi=pmi2: Debian's Open MPI speaks PMIx only, and would die in MPI_Init.
    if (set("SLURM_STEP_NUM_TASKS") && (set("PMI_RANK") || set("PMI_SIZE")) && !set("PMIX_RANK") &&
        !set("OMPI_COMM_WORLD_SIZE"))
      return "srun started rowtrace with Slurm's PMI-2, which this rowtrace's Open MPI does not "
             "speak; run "
             "srun --mpi=pmix, or mpirun inside the allocation";
    return "";
  }
  if (world < launched)
    return "the launcher started " + n + " processes but MPI sees " + std::to_string(world) +
           " (this rowtrace's Open MPI does not speak that launcher's PMI); run Open MPI's mpirun, "
           "or srun --mpi=pmix";
  return "";
}

}  // namespace rowtrace

namespace rowtrace {

int LaunchRank() {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMIX_RANK", "PMI_RANK", "SLURM_PROCID"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0') return std::atoi(value);
  }
  return 0;
}

}  // namespace rowtrace
