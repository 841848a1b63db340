#!/usr/bin/env bash
# Time to reach 40 dB PSNR on whitted, rowtrace against POV-Ray (+AM1/+AM2 at several +A and
# +R), each against its own 256-samples-per-pixel reference (cached under out/quality/).
# Writes docs/bench/peers-quality.md. Run by `make bench-peers`, which installs POV-Ray.
#   bench/peers-quality.sh BUILD [--quick] [--out DIR] [--runs N] [--size WxH]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_options=(--runs --size)
bench_args docs/bench "$@"
command -v povray >/dev/null ||
  { echo "peers-quality.sh: 'povray' not found; install it with 'scripts/install-deps.sh peers'" >&2; exit 1; }
args=("$build" --out "$out")
((quick)) && args+=(--quick)
for o in "${bench_options[@]}"; do [[ -n ${bench_opt[$o]:-} ]] && args+=("$o" "${bench_opt[$o]}"); done
exec "$PY" bench/peers-quality.py "${args[@]}"
