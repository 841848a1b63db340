#!/usr/bin/env bash
# A moving big mesh: a displaced sphere of 1M triangles (made by displaced_sphere) turning
# and travelling over a floor, 60 frames at 320x240 --aa 1 in one process. Per-frame build
# seconds from the sequence report, and the sequence's wall, of this build (the frames
# share the mesh's BVH through Embree instances) against --baseline, a rowtrace that
# rebuilds it every frame, alternating A B A B. Writes docs/bench/animation-mesh.md; CSV
# and JSON under --out.
#   bench/animation-mesh.sh BUILD [--quick] [--out DIR] [--baseline PATH/TO/rowtrace] [--runs N]
#   (--quick: 200k triangles, 24 frames, 1 run)
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=bench/lib.sh
source bench/lib.sh
bench_options=(--baseline --runs)
bench_args out/animation-mesh "$@"
[[ -x $build/displaced_sphere ]] || { echo "animation-mesh.sh: no $build/displaced_sphere (make build)" >&2; exit 2; }
args=("$build" --out "$out")
((quick)) && args+=(--quick)
[[ -n ${bench_opt[--baseline]:-} ]] && args+=(--baseline "${bench_opt[--baseline]}")
[[ -n ${bench_opt[--runs]:-} ]] && args+=(--runs "${bench_opt[--runs]}")
exec "$PY" bench/animation_mesh.py "${args[@]}"
