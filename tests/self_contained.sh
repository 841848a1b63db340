#!/usr/bin/env bash
# The repository carries every file its tests, benchmarks and docs use: no tracked file
# may name a folder beside the checkout.
set -u
src=$2
cd "$src" || exit 1
outside='\.\.''/shared'  # split so that this file does not match itself
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  hits=$(git grep -n -I -E "$outside" -- . || true)
else
  hits=$(grep -rn -I -E "$outside" --exclude-dir='build*' --exclude-dir=out --exclude-dir=.git . || true)
fi
if [[ -n $hits ]]; then
  echo "FAIL files name a folder outside the repository:"
  echo "$hits"
  exit 1
fi
# The scenes the tests and benchmarks read are in the repository.
for f in scenes/spd/balls-2.nff scenes/spd/balls-4.nff scenes/spd/teapot-2.nff scenes/spd/teapot-3.nff \
  scenes/peers/balls-4.pov scenes/peers/teapot-3.pov scenes/peers/whitted.pov docs/whitted.md; do
  [[ -s $f ]] || { echo "FAIL missing $f"; exit 1; }
done
echo "self-contained: no path outside the repository"
