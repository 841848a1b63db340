#!/usr/bin/env bash
# Time to first pixel on big meshes: displaced spheres of 1M, 3M and 10M triangles (made
# by displaced_sphere into a temporary folder, deleted afterwards), each loaded and
# rendered at 800x600 --aa 4 by one process (2 threads, and --threads 1) and by
# `mpirun -np 2 --threads 1`; with --baseline, the same runs of another rowtrace binary,
# alternating with ours (A B A B). Load and render seconds from the reports, peak memory
# from /usr/bin/time (one process) or the report (rank 0 under mpirun). Writes
# docs/bench/load.md (with obj_import_bench's comparison of the two OBJ readers on small
# files), docs/bench/load.csv (every run) and the figure docs/bench/load.png.
# Usage: bench/load.sh BUILD [--quick] [--out DIR] [--baseline PATH/TO/rowtrace] [--runs N]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_options=(--baseline --runs)
bench_args docs/bench "$@"
runs=${bench_opt[--runs]:-3} sizes=(1000000 3000000 10000000) baseline=${bench_opt[--baseline]:-}
((quick)) && runs=${bench_opt[--runs]:-1} sizes=(1000000 3000000)
[[ -x $build/displaced_sphere ]] || { echo "load.sh: no $build/displaced_sphere (make build)" >&2; exit 2; }
[[ -z $baseline || -x $baseline ]] || { echo "load.sh: baseline $baseline is not executable" >&2; exit 2; }
mpirun=("${MPIRUN[@]}" -np 2)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for n in "${sizes[@]}"; do "$build/displaced_sphere" "$n" "$work/sphere-$n.obj"; done
load_start=$(cut -d' ' -f1 /proc/loadavg)

binaries=("new $ROWTRACE")
[[ -n $baseline ]] && binaries+=("base $baseline")
configs=("1p2t" "1p1t" "np2t1")
results=$work/results.csv
echo "run,binary,config,triangles,load,parse,broadcast,build,render,peak_mb,bytes" >"$results"
# One render; appends a line to the results.
measure() {  # binary-name binary config mesh-size run
  local name=$1 bin=$2 config=$3 n=$4 run=$5 mesh=$work/sphere-$n.obj
  local args=(render "$mesh" --size 800x600 --aa 4 -q --no-image --report "$work/r.json")
  local cmd=("$bin" "${args[@]}")
  case $config in
    1p2t) cmd+=(--threads 2) ;;
    1p1t) cmd+=(--threads 1) ;;
    np2t1) cmd=("${mpirun[@]}" "$bin" "${args[@]}" --threads 1) ;;
  esac
  # A run that fails (killed from outside on a shared machine) is tried once more, then left out.
  rm -f "$work/r.json"
  if ! /usr/bin/time -f %M -o "$work/rss" "${cmd[@]}" 2>/dev/null && ! /usr/bin/time -f %M -o "$work/rss" "${cmd[@]}" 2>/dev/null; then
    echo "load.sh: $name $config $n failed twice; left out" >&2
    return 0
  fi
  "$PY" - "$work/r.json" "$work/rss" "$run,$name,$config,$n" "$(stat -c %s "$mesh")" "$config" >>"$results" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
s = j["seconds"]
# One process: the whole process's peak (the baseline's report has none); under mpirun,
# rank 0's own, from its report (time would see only mpirun).
peak = int(open(sys.argv[2]).read().split()[-1]) * 1024 / 1e6 if sys.argv[5] != "np2t1" else j.get("peak_memory_mb", float("nan"))
print("%s,%.4f,%s,%s,%s,%.4f,%.1f,%s" % (sys.argv[3], s["load"], s.get("parse", ""), s.get("broadcast", ""),
                                         s.get("build", ""), s["render"], peak, sys.argv[4]))
PY
}
for ((run = 1; run <= runs; run++)); do
  for n in "${sizes[@]}"; do
    for config in "${configs[@]}"; do
      for entry in "${binaries[@]}"; do
        read -r name bin <<<"$entry"
        # The baseline's --threads 1 row would only add minutes: left out.
        [[ $name == base && $config == 1p1t ]] && continue
        echo "load.sh: run $run, $name, $config, $n triangles" >&2
        measure "$name" "$bin" "$config" "$n" "$run"
      done
    done
  done
done
cp "$results" docs/bench/load.csv
# Which reader small files take: the plain reader against tinyobjloader, 100 to 100k triangles.
readers=""
if [[ -x $build/obj_import_bench ]]; then
  readers=$work/readers.json
  "$build/obj_import_bench" --benchmark_repetitions=$((runs < 3 ? 3 : runs)) --benchmark_report_aggregates_only=true \
    --benchmark_format=json >"$readers" 2>/dev/null
fi
machine="$(bench_machine); load average $load_start at the start, $(cut -d' ' -f1 /proc/loadavg) at the end"
"$PY" bench/load_report.py "$results" "$runs" "$machine" "$out/load.md" "$out/load.png" $readers
