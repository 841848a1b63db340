#!/usr/bin/env bash
# How close the full render comes to Embree alone, and where the rest of its time goes:
# docs/bench/embree.md. For each scene, build/embree_replay_bench records one frame's ray
# packets, then times the full render against replaying those packets through Embree
# (medians of repetitions, one thread); perf, when present, splits the render's samples by
# library and function. build/flat_vs_bvh_bench shows where the flat intersector stops
# paying. Usage: bench/embree.sh BUILD [--quick] [--out DIR]
# The replay needs a renderer that records its rays (ROWTRACE_RAY_LOG), which builds
# that render do not have: it is built beside BUILD, in BUILD-raylog.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_args docs/bench "$@"
raylog=$build-raylog
cmake -S . -B "$raylog" -G Ninja -DCMAKE_BUILD_TYPE=Release -DROWTRACE_RAY_LOG=ON >/dev/null
cmake --build "$raylog" --target embree_replay_bench >/dev/null
for tool in "$raylog/embree_replay_bench" "$build/flat_vs_bvh_bench"; do
  [[ -x $tool ]] || { echo "embree.sh: no $tool (Google Benchmark missing at configure time?)" >&2; exit 2; }
done
reps=5
min_time=1.0
((quick)) && reps=3 && min_time=0.2
size=600x600
spd=scenes/spd
out=$out/embree.md
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# soft.json: area lights and ambient occlusion, whose rays are nearly all shadow queries.
scenes=(whitted "$spd/balls-4.nff" "$spd/teapot-3.nff" scenes/examples/soft.json)
for scene in "${scenes[@]}"; do
  name=$(basename "$scene" .nff)
  "$raylog/embree_replay_bench" --scene "$scene" --size "$size" --aa 4 \
    --benchmark_repetitions=$reps --benchmark_min_time=$min_time --benchmark_report_aggregates_only=true \
    --benchmark_format=json >"$work/$name.json" 2>"$work/$name.log"
  if command -v perf >/dev/null && perf record -q -o "$work/$name.perf" "$ROWTRACE" render "$scene" -o "$work/$name.png" --size "$size" \
    --aa 4 --threads 1 --quiet >/dev/null 2>&1; then
    perf report -i "$work/$name.perf" --no-children --sort dso --stdio 2>/dev/null >"$work/$name.dso" || true
    perf report -i "$work/$name.perf" --no-children --sort sym --stdio 2>/dev/null >"$work/$name.sym" || true
  fi
done
"$build/flat_vs_bvh_bench" --benchmark_min_time=$min_time --benchmark_format=json >"$work/flat.json" 2>/dev/null

"$PY" - "$work" "$size" "$reps" "$(bench_machine)" "$(date -u +%Y-%m-%d)" "${scenes[@]}" >"$out.tmp" <<'EOF'
import json, os, re, sys
work, size, reps, machine, day = sys.argv[1:6]
scenes = sys.argv[6:]
print("## The render against Embree alone")
print()
print(f"Machine: {machine}. Produced by `bench/embree.sh` on {day}.")
print()
print(f"`build/embree_replay_bench` renders one {size} frame with `--aa 4` on one thread while")
print("recording every ray packet it sends (primary, shadow, reflected, refracted), then times")
print("the full render (`render_full`, with the intersector `rowtrace render` picks) against")
print("replaying those packets through Embree's BVH without shading (`replay`: all of them, and")
print(f"each kind alone). Medians of {reps} repetitions. *share*: the render's rays per second")
print("over Embree's, all packets; above 100 % the render beats Embree alone, which happens where")
print("it takes the flat intersector (scenes of a few primitives).")
print()
print("| scene | rays | intersector | render ms | replay ms | closest-hit ms | shadow ms | share |")
print("| --- | ---: | --- | ---: | ---: | ---: | ---: | ---: |")
for scene in scenes:
    name = os.path.basename(scene).removesuffix(".nff")
    data = json.load(open(f"{work}/{name}.json"))
    med = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name") == "median":
            med[b["run_name"].split("/")[0]] = b
    log = open(f"{work}/{name}.log").read()
    m = re.search(r"(\d+) rays in (\d+) packets; the render's intersector: (\w+)", log)
    rays, intersector = int(m.group(1)), m.group(3)
    ms = lambda k: med[k]["cpu_time"]
    share = med["render_full"]["rays_per_second"] / med["replay_embree"]["rays_per_second"]
    print(f"| {name} | {rays:,} | {intersector} | {ms('render_full'):.0f} | {ms('replay_embree'):.0f} | "
          f"{ms('replay_embree_closest'):.0f} | {ms('replay_embree_shadow'):.0f} | {100 * share:.0f} % |")
print()
print("Where a render's time goes (`perf record` of `rowtrace render SCENE --size "
      f"{size} --aa 4 --threads 1`, share of samples; PNG writing included):")
print()
for scene in scenes:
    name = os.path.basename(scene).removesuffix(".nff")
    if not os.path.exists(f"{work}/{name}.dso"):
        print(f"- {name}: no profile (`perf` is not installed, or could not record here)")
        continue
    def rows(path, limit):
        out = []
        for line in open(path):
            m = re.match(r"\s+([\d.]+)%\s+(.*\S)", line)
            if m and not m.group(2).startswith("[.] 0x"):
                out.append((float(m.group(1)), m.group(2).replace("[.] ", "").replace("[k] ", "")))
        return out[:limit]
    dsos = ", ".join(f"{d} {p:.0f} %" for p, d in rows(f"{work}/{name}.dso", 4))
    syms = ", ".join(f"`{s.replace('rowtrace::', '')}` {p:.1f} %" for p, s in rows(f"{work}/{name}.sym", 6))
    print(f"- **{name}**: by library: {dsos}. Hottest functions: {syms}.")
print()
print("### Flat intersector against Embree's BVH")
print()
print("`build/flat_vs_bvh_bench`: 16,384 camera-like rays in packets of 8 against N random")
print("spheres or N random triangles, through each intersector; microseconds per pass (lower is")
print("better). Scenes take the flat path while spheres + 2 x triangles + 8 x cones <= 16.")
print()
data = json.load(open(f"{work}/flat.json"))
table = {}
for b in data["benchmarks"]:
    shape, kind, which, n = b["name"].split("/")[:4]
    table.setdefault((shape, kind), {})[(which, int(n))] = b["cpu_time"]
ns = sorted({n for v in table.values() for (_, n) in v})
print("| primitives | query | " + " | ".join(f"N={n} flat / BVH" for n in ns) + " |")
print("| --- | --- | " + " | ".join("---:" for _ in ns) + " |")
for (shape, kind), v in table.items():
    cells = " | ".join(f"{v[('flat', n)]:.0f} / {v[('embree', n)]:.0f}" for n in ns)
    print(f"| {shape} | {kind} | {cells} |")
EOF
mv "$out.tmp" "$out"
cat "$out"
