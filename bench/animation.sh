#!/usr/bin/env bash
# Animation: the built-in orbit rendered as one job against the sum of its frames, against
# separate single-frame jobs, 2 ranks against 1, the simulator's prediction from per-frame
# profiles, and POV-Ray rendering the same orbit with its clock. Writes
# docs/bench/animation.md; CSV and JSON under --out.
#   bench/animation.sh BUILD [--quick] [--out DIR] [--runs N]   (--quick: 24 frames at 320x180)
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=bench/lib.sh
source bench/lib.sh
bench_options=(--runs)
bench_args out/animation "$@"
args=("$build" --out "$out")
((quick)) && args+=(--quick)
[[ -n ${bench_opt[--runs]:-} ]] && args+=(--runs "${bench_opt[--runs]}")
exec "$PY" bench/animation.py "${args[@]}"
