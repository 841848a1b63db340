#!/usr/bin/env bash
# The thin-object guard's cost: object test with its guard against the colour test on
# whitted 1800x1200 --aa 4 --step 4 --interp block, alternating; and `thin` --check-lost.
# Writes docs/bench/guard.md.
#   bench/guard.sh BUILD [--quick] [--out DIR] [--runs N] [--baseline OLD/rowtrace]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_options=(--runs --baseline)
bench_args docs/bench "$@"
args=("$build" --out "$out")
((quick)) && args+=(--quick)
for o in "${bench_options[@]}"; do [[ -n ${bench_opt[$o]:-} ]] && args+=("$o" "${bench_opt[$o]}"); done
exec "$PY" bench/guard.py "${args[@]}"
