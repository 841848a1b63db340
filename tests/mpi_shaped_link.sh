#!/usr/bin/env bash
# Rank 0's link shaped to 20 Mbit/s by tc (the hosts of tests/mpi_netns.sh): every
# schedule and wire still gives one process's file, byte for byte, and the compact wires
# send what they claim. Timings are bench/shaped-link.sh's business, not this test's.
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
if ! netns_shape 20mbit 2>"$WORK/err"; then
  echo "skip: tc cannot shape here: $(cat "$WORK/err")"; exit 77
fi
ip netns exec "$NETNS_SWITCH" tc qdisc show dev "$NETNS_TAG-s0" | grep -q "tbf.*rate 20Mbit" ||
  { echo "FAIL: the shaping did not take"; exit 1; }

ARGS=(render whitted --size 480x64 --aa 4 --threads 1 -q)
"$BIN" "${ARGS[@]}" -o "$WORK/ref.png" || { echo "FAIL: single-process render"; exit 1; }
"$BIN" "${ARGS[@]}" -o "$WORK/ref.pfm" || { echo "FAIL: single-process render"; exit 1; }
fail=0
for sched in paper interleaved dynamic; do
  for wire in png rgb8 float raw; do
    for ext in png pfm; do
      [[ $ext == pfm && ($wire == png || $wire == rgb8) ]] && continue
      if ! netns_mpirun -np 3 "$BIN" "${ARGS[@]}" --schedule $sched --wire $wire -o "$WORK/out.$ext" \
          --report "$WORK/r.json" >"$WORK/log" 2>&1; then
        echo "FAIL: $sched --wire $wire .$ext: mpirun failed"; sed 's/^/  | /' "$WORK/log" | tail -10; fail=1; continue
      fi
      cmp -s "$WORK/out.$ext" "$WORK/ref.$ext" || { echo "FAIL: $sched --wire $wire .$ext: file differs"; fail=1; continue; }
      # What the workers sent per pixel they rendered: at most a sixth of raw for the
      # 8-bit wires (whitted 1800x1200 takes 0.22: docs/cluster.md), under the raw 12 for
      # float, about 12 for raw. No floor for float: a worker that the dynamic schedule
      # happens to give only sky rows sends under 0.2 bytes a pixel.
      python3 - "$WORK/r.json" "$wire" <<'PY' || fail=1
import json, sys
r, wire = json.load(open(sys.argv[1])), sys.argv[2]
bpp = r["wire_bytes_per_pixel"]
limit = {"png": (0, 2.0), "rgb8": (0, 2.0), "float": (0, 8.0), "raw": (12.0, 12.6)}[wire]
hosts = {p["host"] for p in r["per_rank"]}
if r["wire"] != wire or not limit[0] <= bpp <= limit[1] or len(hosts) != 3:
    print("FAIL: --wire %s: report says wire %s, %.3f bytes/pixel, hosts %s" % (wire, r["wire"], bpp, sorted(hosts)))
    sys.exit(1)
PY
    done
  done
  echo "ok: $sched over a 20 Mbit/s link: every wire gives one process's file"
done
exit $fail
