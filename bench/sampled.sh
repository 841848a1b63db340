#!/usr/bin/env bash
# The sampled effects: ambient occlusion, soft shadows and depth of field, each image
# against its renderer's own 1024-samples-a-pixel reference (cached in out/sampled-refs/);
# rowtrace against Tachyon (tachyon-nox) on sc98ao.dat and dnadof.dat, and adaptive
# sampling and interpolation on rowtrace's effects scenes (bench/sampled.py says how).
# Writes docs/bench/sampled.md and docs/bench/sampled.json.
# Usage: bench/sampled.sh BUILD [--quick] [--out DIR] [--runs N] [--size WxH]
set -euo pipefail
cd "$(dirname "$0")/.."
exec /usr/bin/python3 bench/sampled.py "$@"
