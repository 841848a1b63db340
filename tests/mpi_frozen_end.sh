#!/usr/bin/env bash
# A worker that freezes (SIGSTOP) after its last band, while the others still render, no
# longer hangs the job's end: rank 0 renders the rest, writes the whole image, names the
# frozen rank and its host, and ends the job with exit 3 within the rank timeout and a few
# seconds; under each schedule.
#
# Which rank renders which rows is made certain by resuming a journal that lacks three
# rows, which the schedules share out in a known way (dynamic: rank 1, rank 2, rank 0 take
# the first, second and third; interleaved: rank 0, 1, 2; paper: rank 1 the first two, rank
# 2 the third). The victim's row is an empty one between two bands of glass balls, 40 times
# faster than the others': it is stopped once its row is in the journal, and the test checks
# that the job was still running then, with the other rows outstanding.
set -u
BIN=$1
ROOT=$2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
command -v mpirun >/dev/null || { echo "skip: mpirun not installed"; exit 77; }
MPIRUN=(mpirun --oversubscribe --bind-to none --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi)
WORK=$(mktemp -d)
MP=
VICTIM=
cleanup() {
  [ -n "$VICTIM" ] && kill -CONT "$VICTIM" 2>/dev/null
  [ -n "$MP" ] && kill -9 "$MP" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
JOURNAL=(python3 "$ROOT/tests/lib/journal.py")
TIMEOUT=3
fail=0

# Two bands of glass balls, over rows 2-8 and 23-29 of 32, nothing between: a row with
# glass takes some 40 times as long as one without.
python3 - "$WORK/bands.json" <<'PY'
import json, sys
balls = [{"type": "sphere", "center": [-33 + 2 * i, y, 0], "radius": 1, "material": "glass"}
         for y in (2.8, -2.8) for i in range(34)]
json.dump({"camera": {"eye": [0, 0, -10], "look_at": [0, 0, 0], "fov": 45},
           "lights": [{"position": [5, 8, -10]}],
           "materials": [{"name": "glass", "diffuse": 0.1, "reflection": 0.1, "transmission": 0.9,
                          "ior": 1.5, "fresnel": True}],
           "objects": balls}, open(sys.argv[1], "w"))
PY
ARGS=(render "$WORK/bands.json" --size 256x32 --aa 1024 --threads 1)
"$BIN" "${ARGS[@]}" --threads 2 -q -o "$WORK/ref.pfm" --checkpoint "$WORK/full.journal" ||
  { echo "FAIL: the reference render"; exit 1; }

rank_pid() {  # mpirun pid, rank
  local c
  for c in $(pgrep -P "$1"); do
    if tr '\0' '\n' 2>/dev/null </proc/"$c"/environ | grep -qx "OMPI_COMM_WORLD_RANK=$2"; then echo "$c"; return; fi
  done
}

# schedule, victim rank, the victim's (fast) row, then the two slow rows in the order the
# schedule hands them out
trial() {
  local schedule=$1 victim=$2 fast=$3
  shift 3
  local missing=("$fast" "$@")
  "${JOURNAL[@]}" drop "$WORK/full.journal" "$WORK/j" "${missing[@]}"
  rm -f "$WORK/out.pfm"
  ROWTRACE_RANK_TIMEOUT=$TIMEOUT "${MPIRUN[@]}" -x ROWTRACE_RANK_TIMEOUT -np 3 "$BIN" "${ARGS[@]}" \
    --schedule "$schedule" -o "$WORK/out.pfm" --checkpoint "$WORK/j" --resume >"$WORK/log" 2>&1 &
  MP=$!
  # Python is too slow to poll with: the journal's size says when a row came, and od which.
  local base record=$((16 + 13 * 256)) waited=0
  base=$(stat -c %s "$WORK/j")
  while [ "$(stat -c %s "$WORK/j")" -lt $((base + record)) ]; do
    sleep 0.005
    waited=$((waited + 1))
    if [ $waited -gt 12000 ] || ! kill -0 "$MP" 2>/dev/null; then
      echo "FAIL: $schedule: no row reached the journal"; sed 's/^/  | /' "$WORK/log"; fail=1; return 1
    fi
  done
  VICTIM=$(rank_pid "$MP" "$victim")
  [ -n "$VICTIM" ] && kill -STOP "$VICTIM"
  local t0 first in_at_stop
  t0=$(date +%s%N)
  first=$(od -An -t d4 -j $((base + 4)) -N 4 "$WORK/j" | tr -d ' ')
  in_at_stop=$((($(stat -c %s "$WORK/j") - base) / record - 1))
  if [ -z "$VICTIM" ] || [ "$first" != "$fast" ] || ! kill -0 "$MP" 2>/dev/null || [ "$in_at_stop" -ge $# ]; then
    # The victim's row was not the first in, the job had ended, or every other row was in:
    # not the case this test is about.
    echo "note: $schedule: rank $victim was stopped too late (first row in: $first, others in: $in_at_stop); again"
    [ -n "$VICTIM" ] && kill -CONT "$VICTIM"
    wait "$MP"; MP=; VICTIM=
    return 2
  fi
  local n=0
  while kill -0 "$MP" 2>/dev/null && [ $n -lt 300 ]; do sleep 0.1; n=$((n + 1)); done
  if kill -0 "$MP" 2>/dev/null; then
    echo "FAIL: $schedule: the job still runs 30 s after rank $victim froze"; kill -9 "$MP"
  fi
  wait "$MP"
  local rc=$? ms=$((($(date +%s%N) - t0) / 1000000))
  kill -CONT "$VICTIM" 2>/dev/null
  MP= VICTIM=
  local bad=0
  [ $rc = 3 ] || { echo "FAIL: $schedule: exit $rc, not 3"; bad=1; }
  [ $ms -le $(((TIMEOUT + 5) * 1000)) ] || { echo "FAIL: $schedule: took $ms ms after the stop"; bad=1; }
  cmp -s "$WORK/out.pfm" "$WORK/ref.pfm" || { echo "FAIL: $schedule: the image is not the whole one"; bad=1; }
  grep -q "^error: rank $victim on $(hostname) stopped answering after its last band: the image .* is whole and written" "$WORK/log" ||
    { echo "FAIL: $schedule: no line naming rank $victim and its host"; bad=1; }
  if [ $bad = 0 ]; then
    echo "ok: $schedule: rank $victim frozen after its last band ($in_at_stop of $# other rows in); the whole image, exit 3, $ms ms after the stop"
  else
    sed 's/^/  | /' "$WORK/log"; fail=1
  fi
}

attempt() {  # trial arguments: up to three tries, slower each time is not needed (the rows are fixed)
  local k
  for k in 1 2 3; do
    trial "$@"
    [ $? = 2 ] || return
  done
  echo "FAIL: $1: rank $2 never froze before the job's end in 3 tries"; fail=1
}
attempt dynamic 1 15 24 26
attempt interleaved 1 15 4 26
attempt paper 2 15 4 6
exit $fail
