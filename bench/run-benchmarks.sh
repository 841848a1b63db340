#!/usr/bin/env bash
# `make bench`: runs every benchmark and assembles docs/benchmarks.md from the sections
# each one writes under docs/bench/. QUICK=1 runs the short versions.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
runs=5
[[ ${QUICK:-0} == 1 ]] && runs=3
bench/core.sh "$build" "$runs"
for script in bench/interp-sweep.sh bench/scaling.sh bench/paper.sh; do
  [[ -x $script ]] || continue
  if [[ ${QUICK:-0} == 1 ]]; then "$script" "$build" --quick; else "$script" "$build"; fi
done
{
  echo "# Benchmarks"
  echo
  echo "Written by \`make bench\` (\`bench/run-benchmarks.sh\`); each section by its own script."
  echo "This machine is shared: medians, with every run listed."
  for section in docs/bench/*.md; do
    echo
    cat "$section"
  done
} >docs/benchmarks.md
echo "wrote docs/benchmarks.md"
