#!/bin/bash
# Slurm: one rank per node, every core of the node as that rank's threads.
#   sbatch scripts/jobs/slurm.sh [scene] [extra rowtrace options]
#SBATCH --job-name=rowtrace
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=8
#SBATCH --time=00:30:00
#SBATCH --output=rowtrace-%j.log
set -euo pipefail
SCENE=${1:-whitted}
shift || true
ROWTRACE=${ROWTRACE:-$SLURM_SUBMIT_DIR/build/rowtrace}
OUT=${OUT:-$SLURM_SUBMIT_DIR/out}
mkdir -p "$OUT"
# mpirun reads the allocation from Slurm; --bind-to none lets each rank's threads use
# all the cores Slurm gave it.
mpirun --bind-to none --map-by ppr:1:node \
  --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi \
  "$ROWTRACE" render "$SCENE" --threads "$SLURM_CPUS_PER_TASK" --size 1800x1200 --aa 4 \
  -o "$OUT/$SLURM_JOB_ID.png" --report "$OUT/$SLURM_JOB_ID.json" \
  --checkpoint "$OUT/$SLURM_JOB_ID.journal" "$@"
