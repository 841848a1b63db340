#!/usr/bin/env bash
# A worker killed with SIGKILL mid-render ends the job within seconds, non-zero, with a
# line naming the rank and its host, and no image; --resume then completes the journalled
# render into an image byte-identical to an uninterrupted one. A worker that stops
# answering (SIGSTOP) is caught by rank 0's timeout the same way.
set -u
BIN=$1
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
command -v mpirun >/dev/null || { echo "skip: mpirun not installed"; exit 77; }
MPIRUN=(mpirun --oversubscribe --bind-to none --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi)
WORK=$(mktemp -d)
MP=
cleanup() {
  [ -n "$MP" ] && kill -9 "$MP" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
fail=0
# Long enough (a few seconds on two cores) to be caught in the middle.
ARGS=(render whitted --size 160x160 --aa 100 --threads 1)
RECORD=$((16 + 160 * 13))
JOURNAL=(python3 "$2/tests/lib/journal.py")


# Pid of the rank `$2` among the children of mpirun `$1`.
rank_pid() {
  local c
  for c in $(pgrep -P "$1"); do
    if tr '\0' '\n' 2>/dev/null </proc/"$c"/environ | grep -qx "OMPI_COMM_WORLD_RANK=$2"; then echo "$c"; return; fi
  done
}

# Starts a 3-rank render under schedule $2 journalling to $WORK/j, waits for 10 rows in the
# journal, sends signal $1 to rank $3, and waits for the job: sets $rc and $elapsed. Returns
# 2 when the victim had no row left to render when the signal came (its rows $4 to $5 were
# all in the journal after all): on a busy machine the others may be far behind, and then
# the case is another one (tests/mpi_frozen_end.sh's).
interrupt() {
  rm -f "$WORK/j" "$WORK/out.pfm"
  ROWTRACE_RANK_TIMEOUT=3 "${MPIRUN[@]}" -x ROWTRACE_RANK_TIMEOUT -np 3 "$BIN" "${ARGS[@]}" --schedule "$2" \
    -o "$WORK/out.pfm" --checkpoint "$WORK/j" >"$WORK/log" 2>&1 &
  MP=$!
  local waited=0
  while [ "$(stat -c %s "$WORK/j" 2>/dev/null || echo 0)" -lt $((200 + 10 * RECORD)) ]; do
    sleep 0.02
    waited=$((waited + 1))
    [ $waited -gt 3000 ] && { echo "FAIL: no rows journalled in 60 s"; return 1; }
  done
  local victim
  victim=$(rank_pid "$MP" "$3")
  if [ -z "$victim" ]; then
    # On a busy machine the whole job can end between the journal check and the search.
    local n=0
    while kill -0 "$MP" 2>/dev/null && [ $n -lt 50 ]; do sleep 0.1; n=$((n + 1)); done
    if ! kill -0 "$MP" 2>/dev/null; then
      wait "$MP"
      rc=$?
      MP=
      if [ "$rc" = 0 ]; then
        echo "note: SIG$1: the job had finished before rank $3 could be signalled"
        return 2
      fi
      echo "FAIL: job exited $rc before any signal"; sed 's/^/  | /' "$WORK/log"; return 1
    fi
    echo "FAIL: cannot find rank $3 under mpirun"; return 1
  fi
  local t0 t1
  t0=$(date +%s%N)
  kill "-$1" "$victim"
  # Never a hang: 30 s is far past what the job is allowed.
  local n=0
  while kill -0 "$MP" 2>/dev/null && [ $n -lt 300 ]; do sleep 0.1; n=$((n + 1)); done
  if kill -0 "$MP" 2>/dev/null; then
    echo "FAIL: SIG$1: job still running 30 s after the signal"; kill -9 "$MP"; kill -9 "$victim" 2>/dev/null
  fi
  wait "$MP"
  rc=$?
  MP=
  t1=$(date +%s%N)
  elapsed=$(((t1 - t0) / 1000000))
  local left
  left=$(seq "$4" "$5" | grep -cvxF -f <("${JOURNAL[@]}" rows "$WORK/j"))
  if [ "$left" = 0 ]; then
    echo "note: SIG$1: rank $3 had rendered all its rows when it was signalled"
    return 2
  fi
  echo "ok: SIG$1 reached rank $3 with $left of its rows $4-$5 still to render"
}

# interrupt, again with more samples a pixel (slower rows) while the victim was done first;
# ARGS keeps the --aa that worked, for the resumes, whose reference it renders.
interrupt_busy_rank() {
  local aa
  for aa in 100 400 1024; do
    ARGS[5]=$aa
    interrupt "$@"
    local got=$?
    if [ $got != 2 ]; then
      [ $got = 0 ] && "$BIN" "${ARGS[@]}" -q -o "$WORK/ref.pfm"
      return $got
    fi
  done
  echo "FAIL: SIG$1: rank $3 finished its rows before the signal at every --aa tried"
  return 1
}

check_failed_job() {  # signal name, longest allowed ms, what the line must say
  local bad=0
  if [ "$rc" = 0 ]; then echo "FAIL: SIG$1: job exited 0"; bad=1; fi
  if [ "$elapsed" -gt "$2" ]; then echo "FAIL: SIG$1: job took $elapsed ms to end"; bad=1; fi
  if [ -e "$WORK/out.pfm" ]; then echo "FAIL: SIG$1: an image was written"; bad=1; fi
  if ! grep -Eq "$3" "$WORK/log"; then echo "FAIL: SIG$1: no line matching '$3'"; bad=1; fi
  sed 's/^/  | /' "$WORK/log" | grep -v -- '-----'
  [ $bad = 0 ] && echo "ok: SIG$1 ended the job in $elapsed ms with exit $rc"
  [ $bad = 0 ] || fail=1
}

resume() {  # label, extra rowtrace arguments (one word), then launcher words
  local label=$1 extra=$2
  shift 2
  # shellcheck disable=SC2086
  if ! "$@" "$BIN" "${ARGS[@]}" $extra -q -o "$WORK/out.pfm" --checkpoint "$WORK/j" --resume >"$WORK/log" 2>&1; then
    echo "FAIL: $label: resume failed"; sed 's/^/  | /' "$WORK/log"; fail=1; return
  fi
  if cmp -s "$WORK/out.pfm" "$WORK/ref.pfm"; then echo "ok: $label: resumed image identical"
  else echo "FAIL: $label: resumed image differs from the uninterrupted one"; fail=1; fi
}

# OpenMPI itself notices the death and names the rank and node. Under dynamic every rank
# renders to the end: rank 1's rows are any of them.
interrupt_busy_rank KILL dynamic 1 0 159 || exit 1
check_failed_job KILL 10000 "rank 1 .*(on|node) $(hostname)"
cp "$WORK/j" "$WORK/j.saved"
resume "mpirun -np 2" "" "${MPIRUN[@]}" -np 2
cp "$WORK/j.saved" "$WORK/j"
resume "one process" "" env

# A stopped rank is alive to OpenMPI; rank 0's timeout (3 s here) names it. Under paper,
# rank 1 renders the first half (sky: it is done in a blink) and rank 2 the second: rank 2.
interrupt_busy_rank STOP paper 2 80 159 || exit 1
check_failed_job STOP 15000 "^error: rank 2 on $(hostname) stopped answering"
resume "paper, mpirun -np 3" "--schedule=paper" "${MPIRUN[@]}" -np 3
exit $fail
