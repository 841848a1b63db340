#!/bin/bash
# Slurm: one rank per task, --cpus-per-task threads each.
#   sbatch [--nodes=N --ntasks-per-node=R --cpus-per-task=T] scripts/jobs/slurm.sh [scene] [rowtrace options]
# The job's log is rowtrace-JOBID.log in the folder sbatch ran in. Slurm creates no folder
# for a log, so one kept with the images needs the folder first:
#   mkdir -p out && sbatch --output=out/rowtrace-%j.log scripts/jobs/slurm.sh ...
# Options after the scene override the script's own (a repeated rowtrace option takes
# its last value). The environment sets the rest:
#   ROWTRACE  the binary (default: build/rowtrace in the folder sbatch was run from, else
#             the installed one)
#   OUT       the folder for image, report and journal (default: out/ there)
#   SIZE, AA, THREADS   default 1800x1200, 4, and --cpus-per-task
#   LAUNCH    mpirun (default) or srun (srun --mpi=pmix)
#   JOURNAL   the journal: a new job given an old journal continues it
# The job journals every row. Requeued (scontrol requeue, or a node failure under
# --requeue), it keeps its job id and so its journal, and renders only the missing rows.
#SBATCH --job-name=rowtrace
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=1
#SBATCH --cpus-per-task=8
#SBATCH --time=00:30:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=rowtrace-%j.log
set -euo pipefail
SCENE=${1:-whitted}
shift || true
submit=${SLURM_SUBMIT_DIR:-$(pwd)}
# The build in the submit folder, else the installed rowtrace.
if [[ -z ${ROWTRACE:-} ]]; then
  ROWTRACE=$submit/build/rowtrace
  [[ -x $ROWTRACE ]] || ROWTRACE=$(command -v rowtrace || echo "$ROWTRACE")
fi
OUT=${OUT:-$submit/out}
mkdir -p "$OUT"
name=rowtrace-$SLURM_JOB_ID
resume=()
if [[ -n ${JOURNAL:-} ]]; then
  [[ -s $JOURNAL ]] && resume=(--resume)
else
  JOURNAL=$OUT/$name.journal
  [[ ${SLURM_RESTART_COUNT:-0} -gt 0 && -s $JOURNAL ]] && resume=(--resume)
fi
threads=${THREADS:-${SLURM_CPUS_PER_TASK:-1}}
args=(render "$SCENE" --size "${SIZE:-1800x1200}" --aa "${AA:-4}" --threads "$threads"
  -o "$OUT/$name.png" --report "$OUT/$name.json" --checkpoint "$JOURNAL" "${resume[@]}" "$@")
echo "rowtrace: job $SLURM_JOB_ID, restart ${SLURM_RESTART_COUNT:-0}, ${SLURM_NTASKS:-1} ranks of $threads threads${resume:+, resuming $JOURNAL}"
if [[ ${LAUNCH:-mpirun} == srun ]]; then
  srun --mpi=pmix --cpus-per-task="$threads" "$ROWTRACE" "${args[@]}"
else
  # One rank per task, placed as Slurm placed the tasks; --bind-to none lets each rank's
  # threads use every CPU of its task.
  per_node=${SLURM_NTASKS_PER_NODE%%(*}
  per_node=${per_node%%,*}
  map=(--map-by slot)
  [[ -n $per_node ]] && map=(--map-by "ppr:$per_node:node")
  mpirun -np "${SLURM_NTASKS:-1}" "${map[@]}" --bind-to none \
    --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi \
    "$ROWTRACE" "${args[@]}"
fi
echo "image: $OUT/$name.png"
