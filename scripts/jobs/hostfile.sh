#!/bin/bash
# Any set of machines reachable by ssh without a password, rowtrace at the same path on
# each (the scene need not be there: rank 0 sends its bytes).
#   scripts/jobs/hostfile.sh hosts.txt [scene] [rowtrace options]
# hosts.txt holds one line per machine: "node1 slots=1" (one rank per host, threads
# filling its cores) or "node1 slots=8" (one rank per core). Options after the scene
# override the defaults here (a repeated option takes its last value); the environment
# sets ROWTRACE (build/rowtrace here, else the installed one), OUT (out/ here), SIZE and AA (the scene's own).
set -euo pipefail
HOSTS=${1:?usage: hostfile.sh HOSTFILE [scene] [options]}
SCENE=${2:-whitted}
shift 2 || shift $#
if [[ -z ${ROWTRACE:-} ]]; then  # the build here, else the installed rowtrace
  ROWTRACE=$(pwd)/build/rowtrace
  [[ -x $ROWTRACE ]] || ROWTRACE=$(command -v rowtrace || echo "$ROWTRACE")
fi
OUT=${OUT:-$(pwd)/out}
NP=$(awk '!/^#/ && NF { n += ($2 ~ /^slots=/ ? substr($2, 7) : 1) } END { print n }' "$HOSTS")
mkdir -p "$OUT"
settings=()
[[ -n ${SIZE:-} ]] && settings+=(--size "$SIZE")
[[ -n ${AA:-} ]] && settings+=(--aa "$AA")
mpirun --hostfile "$HOSTS" -np "$NP" --bind-to none \
  --mca pml ob1 --mca btl self,vader,tcp --mca mtl ^ofi \
  "$ROWTRACE" render "$SCENE" "${settings[@]}" -o "$OUT/cluster.png" --report "$OUT/cluster.json" "$@"
echo "image: $OUT/cluster.png"
