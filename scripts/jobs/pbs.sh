#!/bin/bash
# PBS/Torque, as on the paper's NeClus cluster: one rank per processor the scheduler
# grants, one thread each (the paper's setting).
#   qsub -v SCENE=whitted,SIZE=600x600 scripts/jobs/pbs.sh
# The environment sets every render setting: SCENE (whitted), SIZE (1800x1200), AA (4),
# THREADS (1), SCHEDULE (paper), OUT (out/ in the folder qsub was run from), ROWTRACE
# (build/rowtrace there, else the installed one), JOURNAL (a journal to continue), and EXTRA, further rowtrace
# options, which override the others (a repeated option takes its last value).
#PBS -N rowtrace
#PBS -l nodes=5:ppn=1
#PBS -l walltime=00:30:00
#PBS -j oe
set -euo pipefail
cd "${PBS_O_WORKDIR:-.}"
if [[ -z ${ROWTRACE:-} ]]; then  # the build here, else the installed rowtrace
  ROWTRACE=$(pwd)/build/rowtrace
  [[ -x $ROWTRACE ]] || ROWTRACE=$(command -v rowtrace || echo "$ROWTRACE")
fi
OUT=${OUT:-$(pwd)/out}
mkdir -p "$OUT"
name=rowtrace-${PBS_JOBID%%.*}
resume=()
if [[ -n ${JOURNAL:-} ]]; then
  [[ -s $JOURNAL ]] && resume=(--resume)
else
  JOURNAL=$OUT/$name.journal
fi
NP=$(wc -l <"$PBS_NODEFILE")
read -r -a extra <<<"${EXTRA:-}"
# OpenMPI built with Torque support reads $PBS_NODEFILE itself; --hostfile keeps this
# working with a build that is not.
mpirun --hostfile "$PBS_NODEFILE" -np "$NP" --bind-to none \
  --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi \
  "$ROWTRACE" render "${SCENE:-whitted}" --threads "${THREADS:-1}" --size "${SIZE:-1800x1200}" --aa "${AA:-4}" \
  --schedule "${SCHEDULE:-paper}" -o "$OUT/$name.png" --report "$OUT/$name.json" \
  --checkpoint "$JOURNAL" "${resume[@]}" "${extra[@]}"
echo "image: $OUT/$name.png"
