#!/usr/bin/env bash
# Interpolation sweep: step 1..4 x koef 1..8 x row/block x color/object on whitted,
# sphereflake and the SPD teapot, 600x600 and 1800x1200, 4 spp. Each render is compared
# with the full trace (step 1) of the same scene and size. Writes docs/bench/interp-sweep.csv
# and PNG plots next to it, and its section of docs/benchmarks.md as $out/interp.md.
#   bench/interp-sweep.sh [--quick] [--build DIR] [--out DIR]
# --quick: whitted and sphereflake at 600x600, steps 2..4, koef 3 and 6 (about 2 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_args docs/bench "$@"
bin=$ROWTRACE
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

if [ "$quick" = 1 ]; then
  scenes="whitted sphereflake"; sizes="600x600"; steps="2 3 4"; koefs="3 6"; csv="$out/interp-sweep-quick.csv"
else
  scenes="whitted sphereflake scenes/spd/teapot-3.nff"; sizes="600x600 1800x1200"
  steps="2 3 4"; koefs="1 2 3 4 5 6 7 8"; csv="$out/interp-sweep.csv"
fi

field() { "$PY" -c "import json,sys; v=json.load(open(sys.argv[1])); print(v$2)" "$1"; }

echo "scene,size,interp,similar,step,koef,render_s,full_render_s,time_ratio,traced_share,psnr,ssim,max_diff,pixels_over_8,lost_objects,lost_in_bands" > "$csv"
for scene in $scenes; do
  name=$(basename "$scene" .nff)
  for size in $sizes; do
    ref="$tmp/$name-$size-full.png"
    if ! "$bin" render "$scene" --size "$size" --aa 4 -q -o "$ref" --report "$tmp/full.json" 2> "$tmp/err"; then
      echo "interp-sweep.sh: the full render of $scene failed: $(head -1 "$tmp/err")" >&2
      exit 1
    fi
    full_s=$(field "$tmp/full.json" "['seconds']['render']")
    echo "$name,$size,row,object,1,0,$full_s,$full_s,1,1,inf,1,0,0,0,0" >> "$csv"
    for interp in row block; do
      for similar in color object; do
        for step in $steps; do
          for koef in $koefs; do
            img="$tmp/img.png"
            "$bin" render "$scene" --size "$size" --aa 4 -q --interp "$interp" --similar "$similar" \
              --step "$step" --koef "$koef" --check-lost -o "$img" --report "$tmp/r.json"
            "$bin" compare "$ref" "$img" --json > "$tmp/c.json"
            "$PY" - "$tmp/r.json" "$tmp/c.json" "$full_s" >> "$csv" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); c = json.load(open(sys.argv[2])); full = float(sys.argv[3])
t = r["seconds"]["render"]
psnr = "inf" if c["psnr"] is None else "%.4f" % c["psnr"]
print(",".join(str(v) for v in [
    r["scene"].split("/")[-1].removesuffix(".nff"), "%dx%d" % (r["width"], r["height"]), r["interp"], r["similar"],
    r["step"], r["koef"], "%.4f" % t, "%.4f" % full, "%.4f" % (t / full),
    "%.5f" % (r["traced_pixels"] / r["pixels"]), psnr, "%.6f" % c["ssim"], c["max_difference"],
    c["pixels_over_8"], r.get("lost_objects", ""), r.get("lost_in_bands", "")]))
PY
            tail -1 "$csv" >&2
          done
        done
      done
    done
  done
done
"$PY" bench/interp-plot.py "$csv" "$out"
"$PY" bench/interp-summary.py "$csv" "$out" "$quick"
echo "wrote $csv and plots in $out" >&2
