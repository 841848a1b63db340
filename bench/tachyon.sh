#!/usr/bin/env bash
# rowtrace against Tachyon (tachyon-nox) on Tachyon's example scenes, whole process, and
# the .dat reader's speed and memory on a generated VMD-like file (bench/tachyon.py says
# how). Writes docs/bench/tachyon.md and docs/bench/tachyon.csv.
# Usage: bench/tachyon.sh BUILD [--quick] [--out DIR] [--runs N] [--objects N]
set -euo pipefail
cd "$(dirname "$0")/.."
exec /usr/bin/python3 bench/tachyon.py "$@"
