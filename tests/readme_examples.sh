#!/usr/bin/env bash
# Every command of the README's "Using it" block, run as written, in order, in a scratch
# folder whose build/rowtrace is the binary under test: each must exit 0.
set -u
rowtrace=$1
src=$2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/build" && ln -s "$rowtrace" "$tmp/build/rowtrace"
# The block: from "## Using it" to the end of its first ```sh fence.
awk '/^## Using it/ {u = 1; next} u && /^```sh/ {f = 1; next} f && /^```/ {exit} f' "$src/README.md" >"$tmp/commands"
count=$(grep -c . "$tmp/commands")
[[ $count -ge 5 ]] || { echo "FAIL: found $count commands under 'Using it' in README.md"; exit 1; }
if ! command -v mpirun >/dev/null; then
  echo "skip: mpirun not installed"
  exit 77
fi
cd "$tmp" || exit 1
fail=0
while IFS= read -r line; do
  [[ -z $line ]] && continue
  if ! timeout 300 bash -c "$line" </dev/null >"$tmp/log" 2>&1; then
    echo "FAIL (exit $?): $line"
    sed 's/^/  | /' "$tmp/log" | tail -15
    fail=1
  else
    echo "ok: $line"
  fi
done <"$tmp/commands"
# What the block says it leaves behind.
for f in whitted.png big.exr run.json flake.png map.png fast.png rows.csv; do
  [[ -s $f ]] || { echo "FAIL: the examples left no $f"; fail=1; }
done
exit $fail
