#!/usr/bin/env bash
# Quality against ground truth: every uniform (--aa 1/4/9/16/64), interpolated and adaptive
# setting on whitted 1800x1200, teapot-3 and balls-4 1200x1200, against each scene's
# 256-spp reference (cached under out/quality/; delete it to render it again), by PSNR,
# SSIM and render time, settings alternating within each run. Also adaptive depth on
# imbalance and the thin-object check. Writes docs/bench/quality.md, quality.json and a
# quality-against-time plot per scene, docs/bench/quality-SCENE.png.
#   bench/quality.sh BUILD [--quick] [--out DIR] [--runs N] [--target-runs N] [--scale F] [--scenes a,b]
# --scale F renders every image (references included) at F times the sizes above, for a
# machine too slow for the 256-spp references; --quick is --runs 2 --target-runs 3 --scale 0.5.
# --target-runs N (default 7) runs the settings the targets compare, and the depth cases,
# again by themselves, alternating. `python3 bench/quality.py --replot docs/bench/quality.json`
# redraws the plots alone from the figures of the last run.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_options=(--runs --target-runs --scale --scenes)
bench_args docs/bench "$@"
args=(--build "$build" --out "$out")
((quick)) && args+=(--runs 2 --target-runs 3 --scale 0.5)
for o in "${bench_options[@]}"; do [[ -n ${bench_opt[$o]:-} ]] && args+=("$o" "${bench_opt[$o]}"); done
exec "$PY" bench/quality.py "${args[@]}"
