#!/usr/bin/env bash
# Quality against ground truth: every uniform (--aa 1/4/9/16/64), interpolated and adaptive
# setting on whitted 1800x1200, teapot-3 and balls-4 1200x1200, against each scene's
# 256-spp reference (cached under out/quality/; delete it to render it again), by PSNR,
# SSIM and render time, settings alternating within each run. Also adaptive depth on
# imbalance and the thin-object check. Writes docs/bench/quality.md, quality.json and a
# quality-against-time plot per scene, docs/bench/quality-SCENE.png.
#   bench/quality.sh [BUILD] [--runs N] [--scale F] [--scenes a,b] [--quick]
# --scale F renders every image (references included) at F times the sizes above, for a
# machine too slow for the 256-spp references; --quick is --runs 2 --scale 0.5.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build
if [[ $# -gt 0 && $1 != --* ]]; then build=$1; shift; fi
args=()
for a in "$@"; do
  if [[ $a == --quick ]]; then args+=(--runs 2 --scale 0.5); else args+=("$a"); fi
done
[[ -x $build/rowtrace ]] || { echo "quality.sh: no $build/rowtrace; build first" >&2; exit 2; }
exec /usr/bin/python3 bench/quality.py --build "$build" "${args[@]}"
