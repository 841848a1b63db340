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
runs=5
if [[ ${QUICK:-0} == 1 ]]; then
  quick=(--quick)
  runs=3
fi
failed=()
run() {
  echo "== $*" >&2
  "$@" || failed+=("$1")
}
run bench/core.sh "$build" "$runs"
run bench/embree.sh "$build" "${quick[@]}"
run bench/interp-sweep.sh --build "$build" "${quick[@]}"
run bench/scaling.sh "$build" "${quick[@]}"
run bench/paper.sh "$build" "${quick[@]}"
run bench/simulate-check.sh "$build" "${quick[@]}"
{
  echo "# Benchmarks"
  echo
  echo "Written by \`make bench\` (\`bench/run-benchmarks.sh\`) and \`make bench-peers\`; each"
  echo "section by its own script, which its heading names. This machine is shared and"
  echo "noisy: medians, with the runs listed where there are several."
  for section in core embree interp scaling paper simulate peers; do
    [[ -f docs/bench/$section.md ]] || continue
    echo
    cat "docs/bench/$section.md"
  done
} >docs/benchmarks.md.tmp && mv docs/benchmarks.md.tmp docs/benchmarks.md
echo "wrote docs/benchmarks.md" >&2
if ((${#failed[@]})); then
  echo "failed: ${failed[*]}" >&2
  exit 1
fi
