#!/usr/bin/env bash
# A worker that stops in the middle of a render behind a slow link is caught by rank 0's
# timeout; the job never hangs. Rank 0's link is shaped to 10 Mbit/s (the hosts of
# tests/mpi_netns.sh) and the rows are wider than OpenMPI's eager limit over TCP (64 KB),
# so every band a worker sends waits for rank 0 to take it and queues behind the link.
# Rank 1 is stopped (SIGSTOP) once bands are crossing, with bands of it half received.
# When rank 0 took each message with a blocking MPI_Recv it waited there for ever, and
# its watch on silent ranks with it: every one of 11 such trials of a frame and 4 of a
# sequence hung. The same render unstopped still gives one process's image.
set -u
BIN=$1
ROOT=$2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
command -v mpirun >/dev/null || { echo "skip: mpirun not installed"; exit 77; }
command -v tc >/dev/null || { echo "skip: tc (iproute2) not installed"; exit 77; }
WORK=$(mktemp -d)
# shellcheck source=tests/lib/netns_hosts.sh
source "$ROOT/tests/lib/netns_hosts.sh"
trap 'netns_hosts_down; rm -rf "$WORK"' EXIT
netns_hosts_up "$WORK"
rc=$?
[[ $rc == 0 ]] || exit $rc
if ! netns_shape 10mbit 2>"$WORK/err"; then
  echo "skip: tc cannot shape here: $(cat "$WORK/err")"; exit 77
fi
ip netns exec "$NETNS_SWITCH" tc qdisc show dev "$NETNS_TAG-s0" | grep -q "tbf.*rate 10Mbit" ||
  { echo "FAIL: the shaping did not take"; exit 1; }

# One-row bands of 6000 pixels: 72 KB each under --wire raw.
ARGS=(render whitted --size 6000x150 --aa 4 --threads 1 --schedule dynamic --wire raw -q)
SEQ=(render orbit --frames 1-6 --size 2000x200 --aa 4 --threads 1 --schedule dynamic --wire raw -q)
"$BIN" "${ARGS[@]}" -o "$WORK/ref.png" --profile "$WORK/profile.csv" ||
  { echo "FAIL: single-process render"; exit 1; }
python3 - "$WORK/profile.csv" <<'PY' || exit 1
import csv, sys
rows = [r for r in csv.DictReader(l for l in open(sys.argv[1]) if not l.startswith("#"))]
small = min(int(r["bytes"]) for r in rows)
if small <= 65536:
    print("FAIL: a band is %d bytes, within the eager limit: the test would prove nothing" % small)
    sys.exit(1)
PY

# Every rowtrace process of host $1.
host_ranks() {
  local p
  for p in $(ip netns pids "${NS[$1]}" 2>/dev/null); do
    [[ $(cat /proc/"$p"/comm 2>/dev/null) == rowtrace ]] && echo "$p"
  done
}
# Bytes the switch has passed towards rank 0.
into_rank0() {
  ip netns exec "$NETNS_SWITCH" tc -s qdisc show dev "$NETNS_TAG-s0" | awk '/Sent/ {print $2; exit}'
}
ends_all() {
  local ns
  for ns in "${NS[@]}"; do ip netns pids "$ns" | xargs -r kill -9 2>/dev/null; done
}

fail=0
if ! netns_mpirun -np 3 "$BIN" "${ARGS[@]}" -o "$WORK/out.png" >"$WORK/log" 2>&1; then
  echo "FAIL: unstopped render failed"; sed 's/^/  | /' "$WORK/log" | tail -10; fail=1
elif ! cmp -s "$WORK/out.png" "$WORK/ref.png"; then
  echo "FAIL: unstopped render differs from one process"; fail=1
else
  echo "ok: unstopped render over a 10 Mbit/s link gives one process's image"
fi

# Stops rank 1 once 300 KB more have reached rank 0 since it started (bands, not the
# start-up), then gives the job 20 s to end: rank 0's timeout (2 s here) and its
# allowance for the band half received come to about 6 s. Sets $result.
stall() {  # label, output, then rowtrace arguments
  local label=$1 out=$2
  shift 2
  rm -f "$WORK"/out*
  ROWTRACE_RANK_TIMEOUT=2 NETNS_TIMEOUT=100 netns_mpirun -x ROWTRACE_RANK_TIMEOUT -np 3 \
    "$BIN" "$@" -o "$WORK/$out" >"$WORK/log" 2>&1 &
  local mp=$! victim='' n=0 b0
  while [[ -z $victim ]] && kill -0 $mp 2>/dev/null && ((n < 600)); do
    victim=$(host_ranks 1); sleep 0.05; n=$((n + 1))
  done
  b0=$(into_rank0)
  while kill -0 $mp 2>/dev/null && (($(into_rank0) - b0 < 300000)) && ((n < 1200)); do
    sleep 0.05; n=$((n + 1))
  done
  if [[ -z $victim ]] || ! kill -0 $mp 2>/dev/null; then
    wait $mp; result=early; return
  fi
  kill -STOP "$victim"
  n=0
  while kill -0 $mp 2>/dev/null && ((n < 200)); do sleep 0.1; n=$((n + 1)); done
  if kill -0 $mp 2>/dev/null; then
    echo "FAIL: $label: job still running 20 s after rank 1 stopped; rank 0 stands at:"
    if command -v gdb >/dev/null; then
      gdb -p "$(host_ranks 0)" -batch -ex bt 2>/dev/null |
        sed -nE 's/^(#[0-9]+ +(0x[0-9a-f]+ in )?[^ (]+).*/  | \1/p'
    fi
    ends_all; wait $mp; result=hang; return
  fi
  wait $mp
  local rc=$?
  kill -9 "$victim" 2>/dev/null
  # On a loaded machine rank 1 may have sent its last band before the stop: then rank 0
  # rightly writes the whole image and ends with exit 3 (tests/mpi_frozen_end.sh), but
  # nothing was stopped mid-render, which is this test's case: again.
  if [[ $rc == 3 ]] && grep -q "^error: rank 1 on node1 stopped answering after its last band" "$WORK/log"; then
    echo "note: $label: rank 1 had sent its last band when it was stopped; again"
    result=early; return
  fi
  # A sequence may have written the frames finished before the stop; a frame, nothing.
  if [[ $rc == 0 ]] || ! grep -q "^error: rank 1 on node1 stopped answering" "$WORK/log" ||
      [[ -e $WORK/out.png ]]; then
    echo "FAIL: $label: exit $rc after rank 1 stopped, without the line or with an image"
    sed 's/^/  | /' "$WORK/log" | grep -v -- '-----' | head -10
    result=bad; return
  fi
  echo "ok: $label: rank 1 stopped mid-render, the job ended in $((n / 10)) s: $(grep -m1 '^error' "$WORK/log")"
  result=ok
}

trial() {  # label, output, then rowtrace arguments; retries a stop that came too late
  local _
  for _ in 1 2 3 4 5; do
    stall "$@"
    [[ $result == early ]] || break
  done
  case $result in
    ok) ;;
    early) echo "FAIL: $1: rank 1 was never stopped mid-render in 5 tries"; fail=1 ;;
    *) fail=1 ;;
  esac
}

for i in 1 2 3; do trial "frame $i" out.png "${ARGS[@]}"; done
trial "sequence" out-%d.png "${SEQ[@]}"
exit $fail
