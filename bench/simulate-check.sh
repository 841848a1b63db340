#!/usr/bin/env bash
# Checks `rowtrace simulate` against real MPI renders on this machine, then uses it to say
# where each schedule stops scaling on a cluster. For each image size: a profile of one
# local render, real runs on 1, 2 and 3 ranks under each schedule (mpirun, render seconds
# from the report's MPI_Wtime), and the simulator's prediction for each with the `local`
# network and this machine's cores; then predictions for 1..186 ranks on 1 GbE (NeClus).
# Writes docs/bench/simulate.md, figures under docs/figures/, CSV and JSON under --out.
# Usage: bench/simulate-check.sh BUILD [--quick] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_args out/simulate-check "$@"
mkdir -p docs/figures
# The check: real runs paired with profiles, predicted against measured (check.md).
status=0
"$PY" bench/simulate_check.py "$build" "$out" "$quick" || status=$?
((status == 0 || status == 3)) || exit "$status"

# Scaling past this machine: 1..186 single-threaded ranks, two per node, on 1 GbE; with
# this machine's band costs, and with them scaled to the paper's serial times (NeClus, 2013).
declare -A paper_serial=([600x600]=47.7 [1800x1200]=98.7)
scaling=$out/scaling.txt
: >"$scaling"
sizes=(600x600 1800x1200)
for size in "${sizes[@]}"; do
  width=${size%x*}
  # Single-threaded ranks: the per-band median of three one-thread profiles, so that one
  # band slowed by other work on this machine does not pass for an expensive band.
  for i in 0 1 2; do
    "$ROWTRACE" render whitted --size "$size" --aa 4 --threads 1 --quiet -o "$out/profile.png" \
      --profile "$out/profile-$size-$i.csv"
  done
  "$PY" - "$out/profile-$size.csv" "$out"/profile-"$size"-[0-9].csv <<'EOF'
import csv, statistics, sys
# Comment lines ("# width=N wire=png") carry the image width and the wire the bytes are
# for; the median profile keeps them, and each band's bytes (the same in every run).
comments = [l for l in open(sys.argv[2]) if l.startswith("#")]
tables = [list(csv.DictReader(l for l in open(p) if not l.startswith("#"))) for p in sys.argv[2:]]
with open(sys.argv[1], "w") as f:
    f.writelines(comments)
    f.write("band,first_row,rows,seconds,bytes\n")
    for rows in zip(*tables):
        s = statistics.median(float(r["seconds"]) for r in rows)
        f.write("%s,%s,%s,%.6f,%s\n" % (rows[0]["band"], rows[0]["first_row"], rows[0]["rows"], s, rows[0]["bytes"]))
EOF
  for speed in here neclus; do
    scale=()
    [[ $speed == neclus ]] && scale=(--serial-seconds "${paper_serial[$size]}")
    for net in 1gbe 10gbe ib100; do
      plot=()
      [[ $net == 1gbe ]] && plot=(--plot "docs/figures/scaling-$size-$speed-1gbe.png")
      "$ROWTRACE" simulate --profile "$out/profile-$size.csv" --width "$width" --network "$net" \
        --workers 1-186 --cores-per-node 2 "${scale[@]}" --json "${plot[@]}" \
        >"$out/scaling-$size-$speed-$net.json" 2>"$out/scaling-$size-$speed-$net.txt"
      sed "s/^/$size $speed $net: /" "$out/scaling-$size-$speed-$net.txt" >>"$scaling"
    done
  done
done

section=docs/bench/simulate.md
{
  cat "$out/check.md"
  echo
  echo "### Where each schedule stops scaling (1 to 186 ranks, 2 single-threaded ranks per node)"
  echo
  echo '`here`: this machine'"'"'s band costs; `neclus`: the same costs scaled to the paper'"'"'s serial'
  echo 'times (47.7 s and 98.7 s on a 2013 Xeon 3.2 GHz). Figures: docs/figures/scaling-*.png.'
  echo
  echo '```'
  cat "$scaling"
  echo '```'
  echo
  echo "Dynamic, this machine's band costs, PNG output (bands as the PNG segments they travel as):"
  echo
  echo "| image | network | ranks | efficiency | speed-up | bound by |"
  echo "| --- | --- | ---: | ---: | ---: | --- |"
  for size in "${sizes[@]}"; do
    for net in 1gbe ib100; do
      "$PY" - "$out/scaling-$size-here-$net.json" "$size" "$net" <<'EOF'
import json, sys
runs = json.load(open(sys.argv[1]))
for r in runs:
    if r["schedule"] == "dynamic" and r["workers"] in (16, 64, 186):
        print("| %s | %s | %d | %.1f %% | %.1f | %s |" % (sys.argv[2], sys.argv[3], r["workers"], 100 * r["efficiency"],
                                                      r["speedup"], r["limit"]))
EOF
    done
  done
} >"$section.tmp"
mv "$section.tmp" "$section"
cat "$section"
if ((status == 3)); then
  echo "simulate-check: the replay prediction is off by more than 15 % (see $section)" >&2
  exit 1
fi
