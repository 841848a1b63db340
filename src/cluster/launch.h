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

// How many processes the launcher says it started together: OpenMPI's, PMI's and srun's
// own counts (OMPI_COMM_WORLD_SIZE, PMI_SIZE, SLURM_STEP_NUM_TASKS); 1 when none says.
int LaunchedProcesses(const std::function<const char*(const char*)>& getenv);

// Why this process cannot be one rank of a job, or empty when it can. With `world` 0,
// before MPI starts: srun started several copies with no MPI process manager (a bare
// `srun -n N`, each would render the whole frame alone), or with a PMI this Open MPI
// does not speak. With the MPI world size MPI found: another launcher started more
// processes than MPI sees.
std::string LaunchProblem(const std::function<const char*(const char*)>& getenv, int world);

}  // namespace rowtrace
