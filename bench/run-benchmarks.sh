#!/usr/bin/env bash
# `make bench`: runs every benchmark and assembles docs/benchmarks.md from the sections
# each one writes under docs/bench/. QUICK=1 runs the short versions. A benchmark that
# fails (a check outside its tolerance included) is reported at the end and makes the
# run fail, after the others have run and the page is assembled.
set -uo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
[[ -x $build/rowtrace ]] || { echo "run-benchmarks.sh: no $build/rowtrace; build first (make build)" >&2; exit 2; }
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
quick=()
[[ ${QUICK:-0} == 1 ]] && quick=(--quick)
failed=()
run() {
  echo "== $*" >&2
  "$@" || failed+=("$1")
}
run bench/core.sh "$build" "${quick[@]}"
run bench/embree.sh "$build" "${quick[@]}"
run bench/isa.sh "$build" "${quick[@]}"
run bench/interp-sweep.sh "$build" "${quick[@]}"
run bench/scaling.sh "$build" "${quick[@]}"
run bench/paper.sh "$build" "${quick[@]}"
run bench/simulate-check.sh "$build" "${quick[@]}"
run bench/wire.sh "$build" "${quick[@]}"
run bench/shaped-link.sh "$build" "${quick[@]}"
# Tachyon's own MPI build, made from Debian's source package, over the same shaped link.
run bench/tachyon-mpi.sh "$build" "${quick[@]}"
run bench/quality.sh "$build" "${quick[@]}"
run bench/animation.sh "$build" "${quick[@]}"
# ANIMATION_BASELINE=PATH/rowtrace: a binary that rebuilds a moving mesh's BVH every frame
# (before FrameAccels), alternating with this one.
run bench/animation-mesh.sh "$build" "${quick[@]}" ${ANIMATION_BASELINE:+--baseline "$ANIMATION_BASELINE"}
run bench/guard.sh "$build" "${quick[@]}"
run bench/tachyon.sh "$build" "${quick[@]}"
run bench/sampled.sh "$build" "${quick[@]}"
# LOAD_BASELINE=PATH/rowtrace adds another binary's loads, alternating with these.
run bench/load.sh "$build" "${quick[@]}" ${LOAD_BASELINE:+--baseline "$LOAD_BASELINE"}
bench/assemble.sh
if ((${#failed[@]})); then
  echo "failed: ${failed[*]}" >&2
  exit 1
fi
