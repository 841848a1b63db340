#!/usr/bin/env bash
# What each --wire costs and saves on real frames (bench/wire_bench.cpp): encoding time
# per row and bytes per pixel, the PNG segment's zlib level, and rank 0's end of a PNG
# frame (joining segments, against encoding at the end, against libpng alone) for
# whitted 1800x1200, teapot-3 and balls-4 1200x1200, all --aa 4. Medians of repetitions
# taken in one run. Writes docs/bench/wire.md.
# Usage: bench/wire.sh BUILD_DIR [--quick]
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_args docs/bench "$@"
[[ -x $build/wire_bench ]] || { echo "wire.sh: no $build/wire_bench (Google Benchmark missing at configure time?)" >&2; exit 2; }
reps=5 min_time=0.5
((quick)) && reps=3 min_time=0.1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
scenes=("whitted 1800x1200" "scenes/spd/teapot-3.nff 1200x1200" "scenes/spd/balls-4.nff 1200x1200")
for entry in "${scenes[@]}"; do
  read -r scene size <<<"$entry"
  name=$(basename "$scene" .nff)
  "$build/wire_bench" --scene "$scene" --size "$size" --benchmark_repetitions=$reps --benchmark_min_time=$min_time \
    --benchmark_report_aggregates_only=true --benchmark_format=json >"$work/$name.json" 2>/dev/null
done
"$PY" - "$work" "$reps" "$(bench_machine)" "${scenes[@]}" >"$out/wire.md" <<'PY'
import json, os, sys
work, reps, machine, scenes = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4:]
print("## What travels: the wires")
print()
print("Machine: %s. `bench/wire.sh`: `wire_bench` renders each frame once (`--aa 4`), then "
      "encodes every row of it as a band, each wire in turn; medians of %s repetitions in one run. "
      "*bytes/px*: the band messages' bytes per pixel, headers included; *per row*: encoding time "
      "of one row on one thread (the render threads do it as each band finishes)." % (machine, reps))
print()
print("| scene | wire | bytes/px | per row | x raw bytes |")
print("| --- | --- | ---: | ---: | ---: |")
ends = []
for entry in scenes:
    scene, size = entry.split()
    name = os.path.basename(scene).replace(".nff", "")
    data = json.load(open(os.path.join(work, name + ".json")))
    med = {b["run_name"]: b for b in data["benchmarks"] if b.get("aggregate_name") == "median"}
    raw = med["encode_raw"]["bytes_per_pixel"]
    for wire in ["png", "rgb8", "float", "raw"]:
        b = med["encode_" + wire]
        print("| %s %s | %s | %.3f | %.1f us | %.3f |" % (name, size, wire, b["bytes_per_pixel"],
                                                          b["seconds_per_row"] * 1e6, b["bytes_per_pixel"] / raw))
    ends.append((name, size, med))
print()
print("PNG segments, one row each, at two zlib levels (bytes of the deflated data alone):")
print()
print("| scene | level 1 | level 6 | level 6 time / level 1 |")
print("| --- | ---: | ---: | ---: |")
for name, size, med in ends:
    l1, l6 = med["png_segment_level/1"], med["png_segment_level/6"]
    print("| %s %s | %.3f bytes/px | %.3f | %.2f |" % (name, size, l1["bytes_per_pixel"], l6["bytes_per_pixel"],
                                                        l6["real_time"] / l1["real_time"]))
print()
print("Rank 0's end of a PNG frame, from the last row's arrival to the file closed: joining the "
      "segments the workers sent (with the fsync the atomic rename needs), against making every "
      "segment at the end on every core, against libpng alone on one thread (the writer rank 0 "
      "used before, without fsync):")
print()
print("| scene | join segments | encode at the end | libpng alone | libpng / join |")
print("| --- | ---: | ---: | ---: | ---: |")
for name, size, med in ends:
    j, e, l = (med[k]["real_time"] for k in ("root_join_segments", "root_encode_all_cores", "root_libpng_alone"))
    print("| %s %s | %.1f ms | %.1f ms | %.1f ms | %.0fx |" % (name, size, j, e, l, l / j))
print()
print("zstd level 1 was chosen for `rgb8` and `float` against LZ4 and zstd level 3 with a "
      "one-off program (LZ4 is no dependency): on whitted's one-row bands zstd 1 gave 0.21 bytes/px "
      "(8-bit) and 3.87 (float), zstd 3 0.21 and 3.79 at 1.0-1.2x the time, LZ4 0.29 and 4.22 at a "
      "third of the time; on balls-4 zstd 1 0.87 and 6.94, LZ4 1.05 and 7.50. zstd 1 sends 17-28 % "
      "fewer 8-bit bytes than LZ4, for about 20 us more a row.")
PY
echo "wrote $out/wire.md"
