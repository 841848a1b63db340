#!/usr/bin/env bash
# The image must not depend on how it was split: mpirun with 1, 2 and 3 ranks, every
# schedule, several thread counts and interpolation modes, compared byte for byte with
# one process (no mpirun), uniform and adaptive sampling. Also the traced-pixel map and the
# report's MPI fields.
set -u
BIN=$1
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
command -v mpirun >/dev/null || { echo "skip: mpirun not installed"; exit 77; }
MPIRUN=(mpirun --oversubscribe --bind-to none --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail=0
SIZE=(--size 72x45 --aa 4)

# Interpolation modes: plain tracing, the paper's row interpolation, block interpolation,
# rows split in halves.
MODES=("--step 1" "--step 3 --koef 3 --similar color" "--step 2 --interp block" "--step 8 --interp bisect")
for m in "${!MODES[@]}"; do
  mode=${MODES[$m]}
  # shellcheck disable=SC2086
  "$BIN" render whitted "${SIZE[@]}" $mode -q -o "$WORK/ref$m.pfm" --traced-map "$WORK/ref$m-map.png" \
    || { echo "FAIL: single-process render ($mode)"; exit 1; }
done

run() {  # label, expected image, then rowtrace render arguments
  local label=$1 ref=$2
  shift 2
  if ! timeout 120 "${MPIRUN[@]}" "$@" >"$WORK/log" 2>&1; then
    echo "FAIL: $label: mpirun exited non-zero"; sed 's/^/  | /' "$WORK/log" | tail -20; fail=1; return
  fi
  if ! cmp -s "$WORK/out.pfm" "$ref"; then echo "FAIL: $label: image differs from one process"; fail=1; return; fi
  echo "ok: $label"
}

for sched in paper interleaved dynamic; do
  for np in 1 2 3; do
    for m in "${!MODES[@]}"; do
      # shellcheck disable=SC2086
      run "$sched -np $np ${MODES[$m]}" "$WORK/ref$m.pfm" -np $np "$BIN" render whitted "${SIZE[@]}" ${MODES[$m]} \
        --schedule $sched --threads 1 -q -o "$WORK/out.pfm"
    done
  done
  # Hybrid: two threads per rank.
  run "$sched -np 2 --threads 2 step 3" "$WORK/ref1.pfm" -np 2 "$BIN" render whitted "${SIZE[@]}" --step 3 --koef 3 \
    --similar color --schedule $sched --threads 2 -q -o "$WORK/out.pfm"
done

# A Tachyon scene, shaded as Tachyon shades it (its own 8-bit rule, fog, clip group,
# textures), is split the same way: one process against 2 and 3 ranks, every schedule,
# plain and interpolated, and with the scene's file sent as its binary scene.
for mode in "--step 1" "--step 2 --interp block"; do
  # shellcheck disable=SC2086
  "$BIN" render molecule --size 96x72 --aa 4 $mode -q -o "$WORK/tref.png" ||
    { echo "FAIL: one process, molecule.dat ($mode)"; exit 1; }
  for sched in paper interleaved dynamic; do
    for np in 2 3; do
      # shellcheck disable=SC2086
      if ! timeout 120 "${MPIRUN[@]}" -np $np "$BIN" render molecule --size 96x72 --aa 4 $mode \
          --schedule $sched --threads 1 -q -o "$WORK/tout.png" >"$WORK/log" 2>&1; then
        echo "FAIL: molecule.dat $sched -np $np: mpirun exited non-zero"; sed 's/^/  | /' "$WORK/log" | tail; fail=1
      elif ! cmp -s "$WORK/tout.png" "$WORK/tref.png"; then
        echo "FAIL: molecule.dat $sched -np $np $mode: image differs from one process"; fail=1
      fi
    done
  done
  echo "ok: molecule.dat ($mode), every schedule, 2 and 3 ranks"
done

# The sampled effects (area lights, ambient occlusion, depth of field) draw every number from
# the pixel, the sample and the bounce: the same image on any ranks, schedules and threads,
# uniform and adaptive, plain and interpolated.
SOFT=("$2/scenes/examples/soft.json" --size 64x40)
for mode in "--aa 4 --step 1" "--aa 4 --step 3 --koef 3" "--aa-max 16 --aa-threshold 4 --step 1"; do
  # shellcheck disable=SC2086
  "$BIN" render "${SOFT[@]}" $mode --threads 2 -q -o "$WORK/sref.pfm" ||
    { echo "FAIL: one process, soft.json ($mode)"; exit 1; }
  for sched in paper interleaved dynamic; do
    for np in 2 3; do
      # shellcheck disable=SC2086
      if ! timeout 120 "${MPIRUN[@]}" -np $np "$BIN" render "${SOFT[@]}" $mode \
          --schedule $sched --threads $((np - 1)) -q -o "$WORK/sout.pfm" >"$WORK/log" 2>&1; then
        echo "FAIL: soft.json $sched -np $np: mpirun exited non-zero"; sed 's/^/  | /' "$WORK/log" | tail; fail=1
      elif ! cmp -s "$WORK/sout.pfm" "$WORK/sref.pfm"; then
        echo "FAIL: soft.json $sched -np $np $mode: image differs from one process"; fail=1
      fi
    done
  done
  echo "ok: soft.json ($mode), every schedule, 2 and 3 ranks"
done

# Every wire gives the file of one process, byte for byte, for 8-bit and float files
# alike (--wire auto picks png, rgb8 and float for these three).
for ext in png ppm pfm; do
  for m in 0 2; do
    # shellcheck disable=SC2086
    "$BIN" render whitted "${SIZE[@]}" ${MODES[$m]} -q -o "$WORK/wref$m.$ext" || { echo "FAIL: one process .$ext"; exit 1; }
  done
  case $ext in
    png) wires="auto png rgb8 float raw" ;;
    ppm) wires="auto rgb8 float raw" ;;
    pfm) wires="auto float raw" ;;
  esac
  for wire in $wires; do
    for sched in paper interleaved dynamic; do
      for m in 0 2; do
        # shellcheck disable=SC2086
        if ! timeout 120 "${MPIRUN[@]}" -np 3 "$BIN" render whitted "${SIZE[@]}" ${MODES[$m]} --schedule $sched \
            --threads 1 --wire $wire -q -o "$WORK/wout.$ext" >"$WORK/log" 2>&1; then
          echo "FAIL: .$ext --wire $wire $sched: mpirun exited non-zero"; sed 's/^/  | /' "$WORK/log" | tail; fail=1
        elif ! cmp -s "$WORK/wout.$ext" "$WORK/wref$m.$ext"; then
          echo "FAIL: .$ext --wire $wire $sched ${MODES[$m]}: file differs from one process"; fail=1
        fi
      done
    done
    echo "ok: .$ext --wire $wire, every schedule"
  done
done
# A wire that cannot carry what the file needs is refused up front.
if "$BIN" render whitted --size 8x8 -q --wire rgb8 -o "$WORK/x.exr" 2>"$WORK/log" || ! grep -q -- "--wire" "$WORK/log"; then
  echo "FAIL: --wire rgb8 with an EXR file was not refused"; fail=1
fi

# The traced-pixel map and the report travel too.
run "dynamic -np 3 traced map" "$WORK/ref2.pfm" -np 3 "$BIN" render whitted "${SIZE[@]}" --step 2 --interp block \
  --threads 1 -q -o "$WORK/out.pfm" --traced-map "$WORK/map.png" --report "$WORK/report.json"
cmp -s "$WORK/map.png" "$WORK/ref2-map.png" || { echo "FAIL: traced-pixel map differs across ranks"; fail=1; }
python3 - "$WORK/report.json" <<'PY' || fail=1
import json, sys
j = json.load(open(sys.argv[1]))
problems = []
if j.get("ranks") != 3: problems.append("ranks %r" % j.get("ranks"))
if j.get("schedule") != "dynamic": problems.append("schedule %r" % j.get("schedule"))
if not j.get("messages") or not j.get("bytes_sent"): problems.append("no messages counted")
ranks = j.get("per_rank", [])
if [r["rank"] for r in ranks] != [0, 1, 2]: problems.append("per_rank %r" % ranks)
elif sum(r["rows"] for r in ranks) != j["height"]: problems.append("rows do not add up to the height")
for r in ranks:
  for k in ("host", "threads", "traced_pixels", "busy_seconds", "idle_seconds", "finish_seconds"):
    if k not in r: problems.append("per_rank lacks " + k)
if problems: print("FAIL: report: " + "; ".join(problems)); sys.exit(1)
print("ok: report has ranks, schedule, messages, bytes_sent, per_rank")
PY

# Every count in the report is the same for one process and for 3 ranks, per schedule:
# the work is the same, only split.
COUNTS=(--size 120x80 --step 3 --aa 4 --threads 1 -q --no-image)
"$BIN" render whitted "${COUNTS[@]}" --report "$WORK/counts-1.json" || { echo "FAIL: counts: one process"; fail=1; }
for sched in paper interleaved dynamic; do
  if ! timeout 120 "${MPIRUN[@]}" -np 3 "$BIN" render whitted "${COUNTS[@]}" --schedule $sched \
      --report "$WORK/counts-3.json" >"$WORK/log" 2>&1; then
    echo "FAIL: counts: $sched -np 3 exited non-zero"; sed 's/^/  | /' "$WORK/log" | tail -20; fail=1; continue
  fi
  python3 - "$WORK/counts-1.json" "$WORK/counts-3.json" "$sched" <<'PY' || fail=1
import json, sys
one, three = (json.load(open(p)) for p in sys.argv[1:3])
keys = ("rays", "primary_samples", "shadow_rays", "secondary_rays", "probe_rays", "traced_pixels",
        "interpolated_pixels", "non_finite_samples", "pixels")
bad = ["%s %s against %s" % (k, three.get(k), one.get(k)) for k in keys if one.get(k) != three.get(k)]
if one.get("probe_rays", 0) == 0: bad.append("the render cast no probe ray, so probe_rays is untested")
if sum(r["traced_pixels"] for r in three["per_rank"]) != three["traced_pixels"]:
    bad.append("per-rank traced_pixels do not add up")
if bad: print("FAIL: counts, %s -np 3: %s" % (sys.argv[3], "; ".join(bad))); sys.exit(1)
print("ok: counts, %s -np 3 equal one process's" % sys.argv[3])
PY
done

# Adaptive sampling: a pixel's corners are shared with whichever pixels a thread traced
# before it and its rounds follow its own samples, so the split must not show in the
# image, the samples map or the samples histogram.
ASIZE=(--size 72x45 --threads 1 -q)
AMODES=("--aa-max 16" "--aa-max 16 --step 3 --similar color" "--aa-max 36 --aa-min 4 --step 2 --interp block"
  "--aa-max 4 --step 16 --interp bisect --similar color")
for m in "${!AMODES[@]}"; do
  # shellcheck disable=SC2086
  "$BIN" render whitted "${ASIZE[@]}" ${AMODES[$m]} -o "$WORK/aref$m.pfm" --traced-map "$WORK/aref$m-map.png" \
    --report "$WORK/aref$m.json" || { echo "FAIL: single-process adaptive render (${AMODES[$m]})"; exit 1; }
  for sched in paper interleaved dynamic; do
    # shellcheck disable=SC2086
    run "adaptive $sched -np 3 ${AMODES[$m]}" "$WORK/aref$m.pfm" -np 3 "$BIN" render whitted "${ASIZE[@]}" \
      ${AMODES[$m]} --schedule $sched -o "$WORK/out.pfm" --traced-map "$WORK/amap.png" --report "$WORK/arep.json"
    cmp -s "$WORK/amap.png" "$WORK/aref$m-map.png" || { echo "FAIL: adaptive samples map differs ($sched)"; fail=1; }
    python3 - "$WORK/aref$m.json" "$WORK/arep.json" <<'PY' || fail=1
import json, sys
one, three = (json.load(open(p)) for p in sys.argv[1:3])
h = one.get("samples_histogram", {})
if len(h) < 2: print("FAIL: adaptive histogram %r has fewer than two sample counts" % h); sys.exit(1)
# A thread reuses the corners it cast for the row above: ray counts follow the split, samples do not.
for k in ("samples_histogram", "traced_pixels", "interpolated_pixels"):
    if one.get(k) != three.get(k): print("FAIL: adaptive %s %r against %r" % (k, three.get(k), one.get(k))); sys.exit(1)
PY
  done
done

# Rank 0 prints a line per rank when it finishes; rank 0 renders nothing under paper.
timeout 120 "${MPIRUN[@]}" -np 3 "$BIN" render whitted "${SIZE[@]}" --schedule paper --threads 1 \
  -o "$WORK/out.pfm" >"$WORK/log" 2>&1
if [ "$(grep -c '^rank [12] (.*finished at' "$WORK/log")" != 2 ] || grep -q '^rank 0 (' "$WORK/log"; then
  echo "FAIL: paper schedule: expected finish lines for ranks 1 and 2 only"; sed 's/^/  | /' "$WORK/log"; fail=1
else
  echo "ok: paper finish lines"
fi
# Lights too bright to add up (two near a float's maximum would overflow a pixel into
# black) are refused by rank 0 before any rank renders: one line, exit 2, no image, as in one
# process. (How non-finite samples would be counted and blackened is a unit test's:
# Render.NonFiniteRadianceBecomesBlackAndIsCounted, on a scene no loader would let through.)
cat >"$WORK/overflow.json" <<'EOF'
{"camera": {"eye": [0, 0, -5], "look_at": [0, 0, 0]},
 "lights": [{"position": [0, 0, -5], "color": 6e17}, {"position": [0, 0.1, -5], "color": 6e17}],
 "materials": [{"name": "m", "ambient": 0}],
 "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]}
EOF
timeout 120 "${MPIRUN[@]}" -np 3 "$BIN" render "$WORK/overflow.json" --size 32x32 -q --schedule paper \
  -o "$WORK/nf3.pfm" >"$WORK/log" 2>&1
rc=$?
if [ $rc != 2 ] || [ "$(grep -c '^error: ' "$WORK/log")" != 1 ] || [ -e "$WORK/nf3.pfm" ] ||
  ! grep -q "lights' colours add up to 1.2e+18" "$WORK/log"; then
  echo "FAIL: lights too bright to add up, under mpirun: exit $rc"; sed 's/^/  | /' "$WORK/log"; fail=1
else
  echo "ok: lights too bright to add up are refused once, before any rank renders"
fi
exit $fail
