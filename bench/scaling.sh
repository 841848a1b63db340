#!/usr/bin/env bash
# Scaling table: whitted and imbalance at 1800x1200 --aa 4; one process with one thread,
# one process with two threads (hybrid), and mpirun -np 2 with one thread per rank for
# each schedule (paper also with -np 3: two workers, as the paper counts them). Medians
# of 3 runs of the render time (MPI_Wtime, start-up excluded; start-up listed apart),
# speed-up over one thread, and every rank's idle seconds from the median run.
#   bench/scaling.sh BUILD [--quick] [--out DIR]     (--quick: 600x400)
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=bench/lib.sh
source bench/lib.sh
bench_args docs/bench "$@"
size=1800x1200 aa=4 runs=3 out=$out/scaling.md
((quick)) && size=600x400
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# measure LABEL LAUNCHER... -- ROWTRACE-ARGS...: runs $runs times, keeps every report.
measure() {
  local label=$1
  shift
  local launcher=()
  while [[ $1 != -- ]]; do launcher+=("$1"); shift; done
  shift
  for ((i = 0; i < runs; i++)); do
    "${launcher[@]}" "$ROWTRACE" render "$@" --quiet --no-image --report "$tmp/$label.$i.json" >/dev/null
  done
}

# One table row per configuration: median render time, speed-up, start-up, messages,
# bytes, idle per rank, and the share of the render the busiest rank was not rendering
# (communication, waiting and skew together: an upper bound on communication).
summarise() {
  "$PY" - "$tmp" "$runs" "$@" <<'PY'
import glob, json, statistics, sys
tmp, runs, scene = sys.argv[1], int(sys.argv[2]), sys.argv[3]
labels = sys.argv[4:]
def load(label):
  reps = [json.load(open("%s/%s.%d.json" % (tmp, label, i))) for i in range(runs)]
  reps.sort(key=lambda r: r["seconds"]["render"])
  return reps[len(reps) // 2], [r["seconds"]["render"] for r in reps]
base, _ = load(labels[0])
t1 = base["seconds"]["render"]
for label in labels:
  med, times = load(label)
  t = med["seconds"]["render"]
  cores = sum(r["threads"] for r in med["per_rank"] if r["rows"] > 0) or 1
  busiest = max(r["busy_seconds"] for r in med["per_rank"])
  idle = " ".join("%d:%.3f" % (r["rank"], r["idle_seconds"]) for r in med["per_rank"])
  speed = t1 / t if t > 0 else 0
  print("| %s | %s | %.3f (%s) | %.2fx | %.0f %% | %.3f | %d | %.1f MB | %s | %.1f %% |" % (
      scene, label, t, " ".join("%.3f" % x for x in sorted(times)), speed, 100 * speed / cores,
      med["seconds"].get("startup", 0), med["messages"], med["bytes_sent"] / 1e6, idle,
      100 * max(0.0, t - busiest) / t if t > 0 else 0))
PY
}

{
  echo "## Scaling across ranks and threads"
  echo
  echo "\`bench/scaling.sh\` ${mode:-(full)}: ${size} --aa ${aa}, median of ${runs}; $(bench_machine)."
  echo "Efficiency is speed-up per core used; \"not rendering\" is the share of the render time"
  echo "the busiest rank spent outside its bands (communication, waiting, skew)."
  echo
  echo "| scene | run | render s (all runs) | speed-up | efficiency | start-up s | messages | sent | idle s by rank | not rendering |"
  echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
  for scene in whitted imbalance; do
    args=("$scene" --size "$size" --aa "$aa")
    measure serial env -- "${args[@]}" --threads 1
    measure hybrid-1x2 env -- "${args[@]}" --threads 2
    labels=(serial hybrid-1x2)
    for sched in dynamic interleaved paper; do
      measure "$sched-np2" "${MPIRUN[@]}" -np 2 -- "${args[@]}" --threads 1 --schedule "$sched"
      labels+=("$sched-np2")
    done
    measure paper-np3 "${MPIRUN[@]}" -np 3 -- "${args[@]}" --threads 1 --schedule paper
    labels+=(paper-np3)
    summarise "$scene" "${labels[@]}"
  done
} >"$tmp/table.md"
if [[ -n $out ]]; then
  mkdir -p "$(dirname "$out")"
  cp "$tmp/table.md" "$out"
  echo "wrote $out"
fi
cat "$tmp/table.md"
