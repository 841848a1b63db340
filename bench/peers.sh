#!/usr/bin/env bash
# rowtrace against Tachyon and POV-Ray on the same scenes, resolution, samples per pixel
# and depth, run in alternation; plus rowtrace's peak memory and small-frame wall time.
# Writes docs/bench/peers.md and docs/bench/peers.csv, both or neither.
# Usage: bench/peers.sh BUILD [--quick] [--out DIR]    (`make bench-peers` installs the peers)
set -euo pipefail
cd "$(dirname "$0")/.."

die() {
  echo "peers.sh: $*" >&2
  exit 1
}

source bench/lib.sh
bench_args docs/bench "$@"

# Full: the issue's sizes and at least 5 runs. Quick: to try the script (under 3 minutes).
if ((quick)); then
  runs=2 spd_size=300 whitted_size=600x400 small_runs=10 mem_runs=1
else
  runs=5 spd_size=1200 whitted_size=1800x1200 small_runs=30 mem_runs=3
fi
spd_dir=scenes/spd
pov_dir=scenes/peers
threads_list=(1 2)
# Interpolation settings tried per scene, against its own --step 1 image at PSNR >= 40 dB;
# the passing one with the fewest rays (traced plus probe rays) is timed.
interp_candidates=("--step 4 --interp block" "--step 3" "--step 2")
min_psnr=40

# ---- peers present? ----
for tool in tachyon povray hyperfine python3; do
  command -v "$tool" >/dev/null ||
    die "'$tool' not found; install the peers with 'scripts/install-deps.sh peers' (or run 'make bench-peers')"
done
[[ -x /usr/bin/time ]] || die "/usr/bin/time not found (Debian package 'time')"
for f in "$spd_dir"/balls-4.nff "$spd_dir"/teapot-3.nff "$pov_dir"/balls-4.pov "$pov_dir"/teapot-3.pov \
  "$pov_dir"/whitted.pov; do
  [[ -r $f ]] || die "scene file $f is missing"
done

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Tachyon picks its library through the libtachyon.so.0 alternative; point it at the
# threads-only (POSIX threads, no OpenMP, no MPI) build of libtachyon-mt-0 whatever
# the alternative says.
tachyon_lib=$(dpkg -L libtachyon-mt-0 2>/dev/null | grep '/libtachyon-mt-thr\.so\.0$' || true)
[[ -n $tachyon_lib && -r $tachyon_lib ]] ||
  die "libtachyon-mt-0 (Tachyon's threads library) is not installed; run 'scripts/install-deps.sh peers'"
mkdir "$tmp/tachyon-lib"
ln -s "$tachyon_lib" "$tmp/tachyon-lib/libtachyon.so.0"
tachyon_bin=$(readlink -f "$(command -v tachyon)")
LD_LIBRARY_PATH=$tmp/tachyon-lib ldd "$tachyon_bin" | grep -q "libtachyon.so.0 => $tmp/tachyon-lib/" ||
  die "could not make $tachyon_bin load $tachyon_lib"

# Every run writes its image as PPM into $tmp (a cheap format for all three), so wall
# times include the same kind of output. Each prints "OWN_SECONDS WALL_SECONDS".
fail_run() {
  echo "peers.sh: run failed: $1" >&2
  echo "--- last lines of its output:" >&2
  tail -15 "$tmp/log" >&2
  exit 1
}

run_rowtrace() { # SCENE SIZE THREADS [EXTRA ARGS...]
  local scene=$1 size=$2 t=$3 start end own
  shift 3
  rm -f "$tmp/r.ppm" "$tmp/r.json"
  local cmd=("$ROWTRACE" render "$scene" --size "$size" --aa 4 --depth 5 --threads "$t" "$@"
    --quiet -o "$tmp/r.ppm" --report "$tmp/r.json")
  start=$EPOCHREALTIME
  "${cmd[@]}" >"$tmp/log" 2>&1 || fail_run "${cmd[*]}"
  end=$EPOCHREALTIME
  own=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["seconds"]["render"])' "$tmp/r.json") ||
    fail_run "${cmd[*]} (no render time in its report)"
  echo "$own $("$PY" -c "print($end - $start)")"
}

run_tachyon() { # NFF WIDTH HEIGHT THREADS
  local start end own
  rm -f "$tmp/t.ppm"
  local cmd=(tachyon "$1" -res "$2" "$3" -aasamples 3 -raydepth 5 -numthreads "$4" -format PPM -o "$tmp/t.ppm")
  start=$EPOCHREALTIME
  LD_LIBRARY_PATH=$tmp/tachyon-lib "${cmd[@]}" >"$tmp/log" 2>&1 || fail_run "${cmd[*]}"
  end=$EPOCHREALTIME
  # Tachyon exits 0 on some failures: trust only its image and its own timing line.
  [[ -s $tmp/t.ppm ]] || fail_run "${cmd[*]} (no image written)"
  own=$(tr '\r' '\n' <"$tmp/log" | awk '/Ray Tracing Time:/ {print $4}')
  [[ -n $own ]] || fail_run "${cmd[*]} (no 'Ray Tracing Time' in its output)"
  echo "$own $("$PY" -c "print($end - $start)")"
}

# POV-Ray at twice the width and height with antialiasing off: exactly 4 primary rays
# per output pixel on a regular 2x2 grid (see the notes in the table for why).
run_povray() { # POV WIDTH HEIGHT THREADS [HEADER]
  local pov=$1 w=$(($2 * 2)) h=$(($3 * 2)) t=$4 header=${5:-} start end own
  rm -f "$tmp/p.ppm"
  local cmd=(povray "+I$(realpath "$pov")" "+W$w" "+H$h" -A -D "+WT$t" +FP "+O$tmp/p.ppm" -V)
  [[ -n $header ]] && cmd+=("+HI$(realpath "$header")")
  start=$EPOCHREALTIME
  (cd "$tmp" && "${cmd[@]}") >"$tmp/log" 2>&1 || fail_run "${cmd[*]}"
  end=$EPOCHREALTIME
  [[ -s $tmp/p.ppm ]] || fail_run "${cmd[*]} (no image written)"
  own=$(sed -n 's/.*Trace Time:.*(\([0-9.]*\) seconds).*/\1/p' "$tmp/log" | head -1)
  [[ -n $own ]] || fail_run "${cmd[*]} (no 'Trace Time' in its output)"
  echo "$own $("$PY" -c "print($end - $start)")"
}

csv=$tmp/peers.csv
meta=$tmp/meta.txt
echo "scene,size,threads,program,setting,run,own_s,wall_s" >"$csv"
: >"$meta"

# bench_scene LABEL ROWTRACE_SCENE WIDTH HEIGHT NFF_OR_EMPTY POV POV_HEADER_OR_EMPTY
bench_scene() {
  local label=$1 scene=$2 w=$3 h=$4 nff=$5 pov=$6 header=$7
  local size=${w}x${h}
  echo "== $label $size" >&2

  # Pick the interpolation setting: full trace and each candidate on 2 threads (the
  # image does not depend on the thread count), compared by rowtrace compare.
  "$ROWTRACE" render "$scene" --size "$size" --aa 4 --depth 5 --threads 2 --quiet \
    -o "$tmp/full.png" >"$tmp/log" 2>&1 || fail_run "rowtrace render $scene --size $size (full trace)"
  local best="" best_rays="" best_psnr="" tried=()
  for cand in "${interp_candidates[@]}"; do
    # shellcheck disable=SC2086  # a candidate is several words on purpose
    "$ROWTRACE" render "$scene" --size "$size" --aa 4 --depth 5 --threads 2 $cand --quiet \
      -o "$tmp/interp.png" --report "$tmp/interp.json" >"$tmp/log" 2>&1 ||
      fail_run "rowtrace render $scene --size $size $cand"
    local psnr rays pass=1
    "$ROWTRACE" compare "$tmp/full.png" "$tmp/interp.png" --min-psnr "$min_psnr" --json >"$tmp/cmp.json" ||
      pass=0
    psnr=$("$PY" -c 'import json,sys; print("%.2f" % json.load(open(sys.argv[1]))["psnr"])' "$tmp/cmp.json")
    rays=$("$PY" -c 'import json,sys; d=json.load(open(sys.argv[1])); print(d["rays"] + d["probe_rays"])' \
      "$tmp/interp.json")
    local traced
    traced=$("$PY" -c 'import json,sys; d=json.load(open(sys.argv[1])); print("%.1f" % (100.0 * d["traced_pixels"] / d["pixels"]))' \
      "$tmp/interp.json")
    tried+=("\`$cand\` $psnr dB, $traced % traced")
    if ((pass)) && { [[ -z $best ]] || ((rays < best_rays)); }; then
      best=$cand best_rays=$rays best_psnr=$psnr
    fi
  done
  local tried_text
  tried_text=$(printf '%s; ' "${tried[@]}")
  tried_text=${tried_text%; }
  if [[ -n $best ]]; then
    echo "interp|$label|$size|$best|$best_psnr|$tried_text" >>"$meta"
  else
    echo "interp|$label|$size||none|$tried_text" >>"$meta"
  fi

  # One untimed round of every program first (file cache, lazy loading).
  run_rowtrace "$scene" "$size" 2 >/dev/null
  [[ -n $nff ]] && run_tachyon "$nff" "$w" "$h" 2 >/dev/null
  run_povray "$pov" "$w" "$h" 2 "$header" >/dev/null

  local t i r
  for t in "${threads_list[@]}"; do
    for ((i = 1; i <= runs; i++)); do
      r=$(run_rowtrace "$scene" "$size" "$t")
      echo "$label,$size,$t,rowtrace,step 1,$i,${r% *},${r#* }" >>"$csv"
      if [[ -n $best ]]; then
        # shellcheck disable=SC2086
        r=$(run_rowtrace "$scene" "$size" "$t" $best)
        echo "$label,$size,$t,rowtrace,$best,$i,${r% *},${r#* }" >>"$csv"
      fi
      if [[ -n $nff ]]; then
        r=$(run_tachyon "$nff" "$w" "$h" "$t")
        echo "$label,$size,$t,tachyon,-aasamples 3,$i,${r% *},${r#* }" >>"$csv"
      fi
      r=$(run_povray "$pov" "$w" "$h" "$t" "$header")
      echo "$label,$size,$t,povray,$((2 * w))x$((2 * h)) -A,$i,${r% *},${r#* }" >>"$csv"
    done
  done
}

bench_scene balls-4 "$spd_dir/balls-4.nff" "$spd_size" "$spd_size" "$spd_dir/balls-4.nff" \
  "$pov_dir/balls-4.pov" bench/peers-spd.inc
bench_scene teapot-3 "$spd_dir/teapot-3.nff" "$spd_size" "$spd_size" "$spd_dir/teapot-3.nff" \
  "$pov_dir/teapot-3.pov" bench/peers-spd.inc
bench_scene whitted whitted "${whitted_size%x*}" "${whitted_size#*x}" "" "$pov_dir/whitted.pov" ""

# ---- rowtrace alone: peak memory and the wall time of a small frame ----
echo "== memory and 64x64" >&2
mem_kib=0
for ((i = 0; i < mem_runs; i++)); do
  cmd=("$ROWTRACE" render "$spd_dir/balls-4.nff" --size 1800x1200 --quiet -o "$tmp/m.png")
  /usr/bin/time -o "$tmp/mem" -f %M "${cmd[@]}" >"$tmp/log" 2>&1 || fail_run "${cmd[*]}"
  k=$(tail -1 "$tmp/mem")
  if ((k > mem_kib)); then mem_kib=$k; fi
done
echo "memory|balls-4.nff 1800x1200|$mem_kib|$mem_runs" >>"$meta"
for small in whitted "$(realpath "$spd_dir/balls-4.nff")"; do
  hyperfine -N --style none --warmup 3 --runs "$small_runs" --export-json "$tmp/hf.json" \
    "$ROWTRACE render $small --size 64x64 --quiet -o $tmp/s.png" \
    >"$tmp/log" 2>&1 || fail_run "hyperfine ... rowtrace render $small --size 64x64"
  "$PY" -c 'import json,sys; r=json.load(open(sys.argv[1]))["results"][0]; print("small|%s|%.4f|%.4f|%.4f|%d" % (sys.argv[2], r["median"], r["min"], r["max"], len(r["times"])))' \
    "$tmp/hf.json" "$(basename "$small")" >>"$meta"
done

versions="Tachyon $(dpkg-query -W -f='${Version}' tachyon-bin-nox 2>/dev/null || echo '?') (Debian \`tachyon-bin-nox\`, library \`$(basename "$tachyon_lib")\`), POV-Ray $(dpkg-query -W -f='${Version}' povray 2>/dev/null || echo '?') (Debian \`povray\`)"
"$PY" bench/peers-report.py "$csv" "$meta" "$tmp/peers.md" "$(bench_machine)" "$versions" "$quick" "$runs"
# Both files or neither: copy next to their places, then rename (atomic in one folder).
mkdir -p "$out"
cp "$csv" "$out"/peers.csv.tmp
cp "$tmp/peers.md" "$out"/peers.md.tmp
mv "$out"/peers.csv.tmp "$out"/peers.csv
mv "$out"/peers.md.tmp "$out"/peers.md
cat "$out"/peers.md
bench/assemble.sh
