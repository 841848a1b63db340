#!/bin/bash
# PBS/Torque, as on the paper's NeClus cluster: one rank per processor the scheduler
# grants, one thread each (the paper's setting).
#   qsub -v SCENE=whitted scripts/jobs/pbs.sh
#PBS -N rowtrace
#PBS -l nodes=5:ppn=1
#PBS -l walltime=00:30:00
#PBS -j oe
set -euo pipefail
cd "${PBS_O_WORKDIR:-.}"
SCENE=${SCENE:-whitted}
ROWTRACE=${ROWTRACE:-./build/rowtrace}
NP=$(wc -l <"$PBS_NODEFILE")
mkdir -p out
# OpenMPI built with Torque support reads $PBS_NODEFILE itself; --hostfile keeps this
# working with a build that is not.
mpirun --hostfile "$PBS_NODEFILE" -np "$NP" --bind-to none \
  --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi \
  "$ROWTRACE" render "$SCENE" --threads 1 --size 1800x1200 --aa 4 --schedule "${SCHEDULE:-paper}" \
  -o "out/$PBS_JOBID.png" --report "out/$PBS_JOBID.json"
