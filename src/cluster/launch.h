// Whether this process was started by an MPI launcher, read from the environment so that a
// plain run never pays for MPI_Init.
#pragma once

#include <functional>
#include <string>

namespace rowtrace {

// True when mpirun (OpenMPI/PMIx), mpiexec (Hydra) or srun with PMIx started this
// process. `getenv` is a parameter for tests.
bool LaunchedByMpirun(const std::function<const char*(const char*)>& getenv);
bool LaunchedByMpirun();

// This process's rank as the launcher announced it, before MPI starts; 0 without one.
int LaunchRank();

}  // namespace rowtrace
