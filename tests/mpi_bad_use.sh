#!/usr/bin/env bash
# Bad use of the distribution options is a plain error (one "error:" line, exit 2, no
# image), alone and under mpirun, where only rank 0 prints it and no rank aborts.
set -u
BIN=$1
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail=0
MPIRUN=(mpirun --oversubscribe --bind-to none --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi -np 2)
have_mpirun=1
command -v mpirun >/dev/null || have_mpirun=0

expect_usage_error() {  # label, pattern the error line must match, then the command
  local label=$1 pattern=$2
  shift 2
  rm -f "$WORK/out.png"
  "$@" >"$WORK/log" 2>&1
  local rc=$? bad=0
  [ $rc = 2 ] || { echo "FAIL: $label: exit $rc, expected 2"; bad=1; }
  [ "$(grep -c '^error: ' "$WORK/log")" = 1 ] || { echo "FAIL: $label: expected one error line"; bad=1; }
  grep -q "^error: .*$pattern" "$WORK/log" || { echo "FAIL: $label: error does not say '$pattern'"; bad=1; }
  grep -q "MPI_ABORT" "$WORK/log" && { echo "FAIL: $label: a rank aborted"; bad=1; }
  [ -e "$WORK/out.png" ] && { echo "FAIL: $label: an image was written"; bad=1; }
  if [ $bad = 0 ]; then echo "ok: $label: $(grep '^error: ' "$WORK/log" | cut -c1-110)"
  else sed 's/^/  | /' "$WORK/log"; fail=1; fi
}

R=(render whitted -o "$WORK/out.png")
"$BIN" "${R[@]}" --size 24x16 -q --checkpoint "$WORK/aa1.journal" || { echo "FAIL: journalled render"; exit 1; }
printf 'not a journal\n' >"$WORK/junk.journal"

for launcher in alone mpirun; do
  L=()
  if [ $launcher = mpirun ]; then
    [ $have_mpirun = 1 ] || { echo "skip: mpirun not installed, its half not run"; continue; }
    L=("${MPIRUN[@]}")
  fi
  expect_usage_error "$launcher: --schedule nonsense" "--schedule: expected paper, interleaved or dynamic" \
    "${L[@]}" "$BIN" "${R[@]}" --size 24x16 --schedule nonsense
  expect_usage_error "$launcher: --resume without --checkpoint" "--resume needs --checkpoint" \
    "${L[@]}" "$BIN" "${R[@]}" --size 24x16 --resume
  expect_usage_error "$launcher: --resume with no journal" "cannot open the journal" \
    "${L[@]}" "$BIN" "${R[@]}" --size 24x16 --checkpoint "$WORK/missing.journal" --resume
  expect_usage_error "$launcher: --resume of a journal from --aa 1 with --aa 4" "other settings" \
    "${L[@]}" "$BIN" "${R[@]}" --size 24x16 --aa 4 --checkpoint "$WORK/aa1.journal" --resume
  expect_usage_error "$launcher: --resume of a journal of another size" "is of a 24x16 image" \
    "${L[@]}" "$BIN" "${R[@]}" --size 32x16 --checkpoint "$WORK/aa1.journal" --resume
  expect_usage_error "$launcher: --resume of a file that is no journal" "not a rowtrace journal" \
    "${L[@]}" "$BIN" "${R[@]}" --size 24x16 --checkpoint "$WORK/junk.journal" --resume
done

# Each rank holds its own buffers to what it may take: rank 0, which gathers the frame,
# refuses a frame too large for an address-space limit, before any rank renders: exit 1,
# one line, no image, no abort.
# AddressSanitizer reserves terabytes of shadow address space, which no ulimit -v allows.
if "$BIN" info | grep -q '^build .*sanitizers'; then
  echo "note: a sanitizer build cannot run under ulimit -v; the address-space limit is not tried"
elif [ $have_mpirun = 1 ]; then
  rm -f "$WORK/big.pfm"
  (ulimit -v 3000000 && timeout 60 "${MPIRUN[@]}" "$BIN" render whitted --size 16000x16000 \
    -o "$WORK/big.pfm") >"$WORK/log" 2>&1
  rc=$?
  if [ $rc = 1 ] && [ "$(grep -c '^error: ' "$WORK/log")" = 1 ] && ! grep -q MPI_ABORT "$WORK/log" &&
    grep -q "^error: out of memory: .* needs at least 3.07 GB .*RLIMIT_AS" "$WORK/log" && [ ! -e "$WORK/big.pfm" ]; then
    echo "ok: mpirun: a frame too large for rank 0's limit is refused"
  else
    echo "FAIL: mpirun: a frame too large for rank 0: exit $rc"; sed 's/^/  | /' "$WORK/log"; fail=1
  fi
fi
exit $fail
