#!/usr/bin/env bash
# Rank 0's link, shaped: three hosts as network namespaces on a bridge (the hosts of
# tests/mpi_netns.sh), the switch port towards rank 0 shaped by tc's token bucket to
# 1 Gbit/s, 100 Mbit/s and 20 Mbit/s, against the same runs unshaped. Every schedule and
# wire, `whitted` 1800x1200 --aa 4, one thread per rank, PNG output; runs alternate over
# every configuration and the median is kept. Each shaped run is then predicted by
# `rowtrace simulate --network RATE,LATENCY` from a one-thread profile of the same wire.
# Writes docs/bench/shaped-link.md, docs/figures/shaped-link.png and CSV under --out.
# Usage: bench/shaped-link.sh BUILD_DIR [--quick] [--out DIR]
set -uo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_args out/shaped-link "$@"
if ((quick)); then
  size=600x400 runs=1 rates=(none 100mbit 20mbit)
else
  size=1800x1200 runs=5 rates=(none 1gbit 100mbit 20mbit)
fi
schedules=(paper interleaved dynamic)
wires=(png rgb8 float raw)
mkdir -p "$out" docs/bench docs/figures
work=$(mktemp -d)
# shellcheck source=tests/lib/netns_hosts.sh
source tests/lib/netns_hosts.sh
trap 'netns_hosts_down; rm -rf "$work"' EXIT
netns_hosts_up "$work"
rc=$?
[[ $rc == 0 ]] || exit $rc
NETNS_TIMEOUT=300

# One-thread profiles (band costs and each band's bytes under each wire) and one-process
# times, beside the runs.
csv=$out/runs.csv
echo "run,rate,schedule,wire,render_s,bytes_sent,wire_bytes_per_pixel" >"$csv"
args=(render whitted --size "$size" --aa 4 --threads 1 -q)
for wire in "${wires[@]}"; do
  "$ROWTRACE" "${args[@]}" --wire "$wire" -o "$work/p.png" --profile "$out/profile-$wire.csv" ||
    { echo "shaped-link.sh: profile failed" >&2; exit 1; }
done
for ((i = 0; i < runs; i++)); do
  "$ROWTRACE" "${args[@]}" -o "$work/one.png" --report "$work/r.json" || exit 1
  "$PY" -c 'import json,sys; r=json.load(open(sys.argv[1])); print("%s,one,one,png,%s,0,0" % (sys.argv[2], r["seconds"]["render"]))' \
    "$work/r.json" "$i" >>"$csv"
  for rate in "${rates[@]}"; do
    netns_shape "$rate" || { echo "shaped-link.sh: tc refused to shape to $rate" >&2; exit 1; }
    for sched in "${schedules[@]}"; do
      for wire in "${wires[@]}"; do
        rm -f "$work/r.json"
        if ! netns_mpirun -np 3 "$ROWTRACE" "${args[@]}" --schedule "$sched" --wire "$wire" -o "$work/out.png" \
          --report "$work/r.json" >"$work/log" 2>&1; then
          echo "shaped-link.sh: $rate $sched $wire failed:" >&2; tail -5 "$work/log" >&2; exit 1
        fi
        cmp -s "$work/out.png" "$work/one.png" || { echo "shaped-link.sh: $rate $sched $wire: image differs" >&2; exit 1; }
        "$PY" -c 'import json,sys; r=json.load(open(sys.argv[1])); print("%s,%s,%s,%s,%s,%s,%s" % (sys.argv[2], sys.argv[3], sys.argv[4], sys.argv[5], r["seconds"]["render"], r["bytes_sent"], r["wire_bytes_per_pixel"]))' \
          "$work/r.json" "$i" "$rate" "$sched" "$wire" >>"$csv"
        echo "run $i $rate $sched $wire: $(tail -1 "$csv" | cut -d, -f5) s" >&2
      done
    done
  done
done
netns_shape none

# The unshaped veth path's round trip, for the model's latency.
rtt_ms=$(ip netns exec "${NS[1]}" ping -c 20 -i 0.01 -q "$NET.1" 2>/dev/null | awk -F/ '/rtt/ {print $5}')
"$PY" bench/shaped_link_report.py "$ROWTRACE" "$out" "${rtt_ms:-0.05}" "$(bench_machine)" "$size" "$runs"
