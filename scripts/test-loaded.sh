#!/usr/bin/env bash
# The whole test suite with every core kept busy beside it (stress-ng --cpu N, one worker a
# core), as on a shared node or a CI machine running other jobs: a test that races a signal
# or a timer must hold there too. Runs it RUNS times in a row (default 1) and stops at the
# first failure. `make test-loaded` installs stress-ng and runs this.
#   scripts/test-loaded.sh BUILD [RUNS]
set -u
build=$1
runs=${2:-1}
command -v stress-ng >/dev/null || { echo "test-loaded: stress-ng is not installed (scripts/install-deps.sh loaded)" >&2; exit 1; }
cores=$(nproc)
# A bound on stress-ng's life, in case this script is killed before it can stop it.
stress-ng --cpu "$cores" --timeout 3h --quiet &
load=$!
trap 'kill "$load" 2>/dev/null; wait "$load" 2>/dev/null' EXIT
sleep 1
kill -0 "$load" 2>/dev/null || { echo "test-loaded: stress-ng did not start" >&2; exit 1; }
for run in $(seq "$runs"); do
  echo "test-loaded: run $run of $runs, with stress-ng --cpu $cores beside it"
  (cd "$build" && ctest --output-on-failure -j "$cores") || { echo "test-loaded: run $run failed" >&2; exit 1; }
done
echo "test-loaded: $runs run(s) passed under load"
