#!/usr/bin/env bash
# The 2013 paper's experiment: whitted at 600x600 and 1800x1200, --aa 4, 1/3/4/5 processes,
# step 1/2/3, threshold 1..5, with the paper's method and with rowtrace's defaults. Writes
# CSV and JSON under --out, the figures under docs/figures/ and docs/bench/paper.md.
# --quick runs a subset (the paper's best settings included) in under 3 minutes.
# Usage: bench/paper.sh BUILD [--quick] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_args out/paper "$@"
mkdir -p docs/figures docs/bench
"$PY" bench/paper_grid.py "$build" "$out" "$quick"
"$PY" bench/plot_paper.py "$out/paper.json" docs/figures
cp "$out/paper.md" docs/bench/paper.md
cat docs/bench/paper.md
