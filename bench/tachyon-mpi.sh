#!/usr/bin/env bash
# rowtrace against Tachyon's own MPI build (bench/build-tachyon-mpi.sh: upstream's
# linux-mpi-thr from Debian's source package, optimised), 3 ranks on the three
# network-namespace hosts of tests/lib/netns_hosts.sh, the switch port towards rank 0
# shaped to 100 Mbit/s (and, for reference, unshaped); one thread per rank; Tachyon's
# dna, balls and teapot scenes at 1024x1024, antialiasing off, both writing a PPM (and
# rowtrace a PNG too, whose rows travel as PNG segments). The figure is the whole mpirun,
# start to exit; runs alternate T R R' T R R' ... and medians and minima are kept. Each
# program's own render time beside it (Tachyon's "Ray Tracing Time", the report's
# seconds.render). Writes docs/bench/tachyon-mpi.md and runs.csv under --out.
# Usage: bench/tachyon-mpi.sh BUILD [--quick] [--out DIR] [--tachyon PATH] [--runs N]
set -uo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_options=(--tachyon --runs)
bench_args out/tachyon-mpi "$@"
runs=${bench_opt[--runs]:-5} rates=(100mbit none) scenes=(dna balls teapot)
((quick)) && runs=${bench_opt[--runs]:-1} scenes=(dna)
tachyon=${bench_opt[--tachyon]:-}
[[ -n $tachyon ]] || tachyon=$(bench/build-tachyon-mpi.sh build-peers) || exit 1
scene_dir=/usr/share/doc/tachyon/examples/scenes
[[ -d $scene_dir ]] || { echo "tachyon-mpi.sh: needs tachyon-doc (scripts/install-deps.sh tachyon)" >&2; exit 2; }
mkdir -p "$out" docs/bench
out=$(realpath "$out")  # the runs go on from the scenes' folder
work=$(mktemp -d)
# shellcheck source=tests/lib/netns_hosts.sh
source tests/lib/netns_hosts.sh
trap 'netns_hosts_down; rm -rf "$work"' EXIT
netns_hosts_up "$work"
rc=$?
[[ $rc == 0 ]] || exit $rc
NETNS_TIMEOUT=300
csv=$out/runs.csv
echo "run,rate,scene,program,wall_s,own_s" >"$csv"
now() { date +%s.%N; }
cd "$scene_dir" || exit 1
for ((i = 0; i <= runs; i++)); do  # run 0 is the untimed round
  for rate in "${rates[@]}"; do
    netns_shape "$rate" || { echo "tachyon-mpi.sh: tc refused to shape to $rate" >&2; exit 1; }
    for scene in "${scenes[@]}"; do
      a=$(now)
      netns_mpirun -np 3 "$tachyon" "$scene.dat" -res 1024 1024 -aasamples 0 -numthreads 1 \
        -format PPM -o "$work/t.ppm" >"$work/tlog" 2>&1 ||
        { echo "tachyon-mpi.sh: Tachyon failed on $scene:" >&2; tail -5 "$work/tlog" >&2; exit 1; }
      b=$(now)
      own=$(sed -n 's/.*Ray Tracing Time: *\([0-9.]*\).*/\1/p' "$work/tlog")
      ((i)) && echo "$i,$rate,$scene,tachyon,$(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.4f", b - a}'),$own" >>"$csv"
      for ext in ppm png; do
        a=$(now)
        netns_mpirun -np 3 "$ROWTRACE" render "$scene.dat" --size 1024x1024 --threads 1 -q \
          -o "$work/r.$ext" --report "$work/r.json" >"$work/rlog" 2>&1 ||
          { echo "tachyon-mpi.sh: rowtrace failed on $scene:" >&2; tail -5 "$work/rlog" >&2; exit 1; }
        b=$(now)
        own=$(bench_field "$work/r.json" '["seconds"]["render"]')
        ((i)) && echo "$i,$rate,$scene,rowtrace-$ext,$(awk -v a="$a" -v b="$b" 'BEGIN {printf "%.4f", b - a}'),$own" >>"$csv"
      done
      echo "run $i $rate $scene: $(tail -3 "$csv" | cut -d, -f4,5 | tr '\n' ' ')" >&2
    done
  done
done
cd - >/dev/null || exit 1
"$PY" - "$csv" "$runs" "$(bench_machine)" >docs/bench/tachyon-mpi.md <<'PY'
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
runs, machine = sys.argv[2], sys.argv[3]
print("## Against Tachyon's MPI build, 3 ranks over a shaped link (`bench/tachyon-mpi.sh`)\n")
print(f"Machine: {machine}. Three hosts as network namespaces on one bridge (all on this "
      "machine's 2 cores), one thread per rank; Tachyon: upstream 0.99b6 `make linux-mpi-thr` "
      "from Debian's source package, with its linux-64-thr optimising flags. 1024x1024, "
      f"antialiasing off. Whole mpirun, start to exit, median (min) of {runs} runs, alternating; "
      "*own*: the render time each reports. Target: 3x at 100 Mbit/s.\n")
print("| link | scene | Tachyon s | rowtrace (PPM) s | rowtrace (PNG) s | ratio PPM | ratio PNG | own: Tachyon / rowtrace s |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
def pick(rate, scene, prog, key):
    return [float(r[key]) for r in rows if r["rate"] == rate and r["scene"] == scene and r["program"] == prog]
for rate in dict.fromkeys(r["rate"] for r in rows):
    for scene in dict.fromkeys(r["scene"] for r in rows):
        t, p, n = (pick(rate, scene, prog, "wall_s") for prog in ("tachyon", "rowtrace-ppm", "rowtrace-png"))
        mt, mp, mn = (statistics.median(v) for v in (t, p, n))
        ot, op = statistics.median(pick(rate, scene, "tachyon", "own_s")), statistics.median(pick(rate, scene, "rowtrace-ppm", "own_s"))
        link = "100 Mbit/s" if rate == "100mbit" else "unshaped"
        print(f"| {link} | {scene} | {mt:.3f} ({min(t):.3f}) | {mp:.3f} ({min(p):.3f}) | {mn:.3f} ({min(n):.3f}) | "
              f"{mt / mp:.2f}x | {mt / mn:.2f}x | {ot:.3f} / {op:.3f} |")
print()
PY
cat docs/bench/tachyon-mpi.md
