#!/usr/bin/env bash
# Animated scenes on the command line: --frames and -o patterns and their exit-2 rules,
# existing frames refused before any rendering, every frame of a sequence byte-identical
# to the frame rendered alone for any ranks, threads and schedule, --checkpoint/--resume
# by the frame log (a half-done frame finished from its rows), the report's per-frame
# times, a frame that cannot be written or a worker that falls silent ending the job, and
# videos through ffmpeg when it is installed.
set -u
BIN=$(realpath "$1")
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
MPIRUN=(mpirun --oversubscribe --bind-to none --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi)
WORK=$(mktemp -d)
BG=
cleanup() {
  [ -n "$BG" ] && kill -9 "$BG" 2>/dev/null
  rm -rf "$WORK"
}
trap cleanup EXIT
fail=0
SIZE=(--size 48x27 --aa 4)
cd "$WORK" || exit 1

expect_exit2() {  # label, expected text in the error, then rowtrace arguments
  local label=$1 text=$2
  shift 2
  "$BIN" "$@" >out.log 2>&1
  local rc=$?
  if [ $rc -ne 2 ]; then echo "FAIL: $label: exit $rc, not 2"; sed 's/^/  | /' out.log; fail=1; return; fi
  if ! grep -qF -- "$text" out.log; then echo "FAIL: $label: no '$text' in: $(cat out.log)"; fail=1; return; fi
  if [ "$(wc -l <out.log)" -ne 1 ]; then echo "FAIL: $label: more than one line"; fail=1; return; fi
  echo "ok: $label"
}

mkdir rules
expect_exit2 "many frames, no pattern" "3 frames need a file name pattern" \
  render orbit "${SIZE[@]}" --frames 1-3 -o rules/one.png
expect_exit2 "--frames on a still scene" "whitted is not animated" render whitted --frames 2-3
expect_exit2 "a pattern for a still scene" "whitted is not animated" render whitted -o rules/w-%d.png
expect_exit2 "--frames past the end" "the scene's frames are 1 to 240" render orbit --frames 239-241
expect_exit2 "--frames backwards" "A-B needs A <= B" render orbit --frames 9-3
expect_exit2 "--frames not a number" "expected all, K or A-B" render orbit --frames 1-x
expect_exit2 "two conversions" "more than one frame number conversion" \
  render orbit --frames 1-2 -o rules/%d-%d.png
expect_exit2 "a conversion other than %d" "a frame pattern takes one %d" \
  render orbit --frames 1-2 -o rules/f-%s.png
expect_exit2 "--traced-map with an animation" "--traced-map: not with an animated scene" \
  render orbit --frames 1-2 -o rules/f-%d.png --traced-map rules/map.png
[ -z "$(ls rules)" ] || { echo "FAIL: a refused render left files: $(ls rules)"; fail=1; }
# A still image's name may hold a percent sign that is no frame number.
if "$BIN" render whitted "${SIZE[@]}" -q -o "still-50%.png" && [ -s "still-50%.png" ]; then
  echo "ok: a still image named with %"
else
  echo "FAIL: a still image named with %"; fail=1
fi

# Existing frames: refused up front (nothing rendered, nothing replaced), or replaced
# with --overwrite.
mkdir over
echo keep >over/f-0003.png
expect_exit2 "an existing frame" "over/f-0003.png exists; --overwrite replaces existing frames" \
  render orbit "${SIZE[@]}" --frames 1-4 -o over/f-%04d.png
if [ "$(ls over)" != "f-0003.png" ] || [ "$(cat over/f-0003.png)" != keep ]; then
  echo "FAIL: the refused render wrote or replaced frames: $(ls over)"; fail=1
fi
if "$BIN" render orbit "${SIZE[@]}" --frames 1-4 -o over/f-%04d.png --overwrite -q &&
  [ "$(ls over | wc -l)" -eq 4 ] && [ "$(head -c 4 over/f-0003.png | tail -c 3)" = PNG ]; then
  echo "ok: --overwrite replaces the frame"
else
  echo "FAIL: --overwrite"; fail=1
fi

# Each frame alone is the reference.
mkdir ref
for f in 1 2 3 4 5 6 7 8 9 10 11 12; do
  "$BIN" render orbit "${SIZE[@]}" --frames $f -q -o ref/$f.pfm || { echo "FAIL: frame $f alone"; exit 1; }
done
if cmp -s ref/1.pfm ref/2.pfm; then echo "FAIL: frames 1 and 2 are the same image"; fail=1; fi
# A render farm's task: the job's one pattern and a chunk of one frame, which lands in the
# file the pattern names for it, alone and under MPI; its profile through a pattern too.
mkdir farm
if "$BIN" render orbit "${SIZE[@]}" --frames 7 -q -o farm/f-%04d.pfm --profile farm/p-%d.csv &&
  [ "$(ls farm | tr '\n' ' ')" = "f-0007.pfm p-7.csv " ] && cmp -s farm/f-0007.pfm ref/7.pfm; then
  echo "ok: --frames 7 with a pattern writes frame 7 alone"
else
  echo "FAIL: --frames 7 with a pattern: $(ls farm | tr '\n' ' ')"; fail=1
fi
if command -v mpirun >/dev/null; then
  rm -f farm/*
  timeout 120 "${MPIRUN[@]}" -np 2 "$BIN" render orbit "${SIZE[@]}" --frames 7 --threads 1 -q \
    -o farm/f-%04d.pfm >farm.log 2>&1
  if [ "$(ls farm)" = f-0007.pfm ] && cmp -s farm/f-0007.pfm ref/7.pfm; then
    echo "ok: --frames 7 with a pattern under mpirun -np 2"
  else
    echo "FAIL: --frames 7 with a pattern under mpirun: $(ls farm)"; sed 's/^/  | /' farm.log | tail -3; fail=1
  fi
fi
# orbit's first frame is whitted, through the sequence's path as through a still render's.
"$BIN" render whitted "${SIZE[@]}" -q -o whitted.pfm
if cmp -s ref/1.pfm whitted.pfm; then echo "ok: orbit's frame 1 is whitted"; else echo "FAIL: orbit's frame 1 is not whitted"; fail=1; fi

same_frames() {  # label, folder of f-N.pfm for frames 1..5 (or 1..$3)
  local f
  for f in $(seq 1 "${3:-5}"); do
    if ! cmp -s "$2/f-$f.pfm" ref/$f.pfm; then echo "FAIL: $1: frame $f differs from it alone"; fail=1; return; fi
  done
  echo "ok: $1"
}

seq_run() {  # label, launcher words, extra rowtrace arguments[, last frame (5)]
  local label=$1 launcher=$2 extra=$3 last=${4:-5} dir
  dir=$(mktemp -d -p .)
  # shellcheck disable=SC2086
  if ! timeout 120 $launcher "$BIN" render orbit "${SIZE[@]}" --frames 1-$last $extra -q -o "$dir/f-%d.pfm" >"$dir.log" 2>&1; then
    echo "FAIL: $label: exit non-zero"; sed 's/^/  | /' "$dir.log" | tail; fail=1; return
  fi
  same_frames "$label" "$dir" "$last"
}
seq_run "one process" "" ""
seq_run "one process, 1 thread" "" "--threads 1"
if command -v mpirun >/dev/null; then
  for sched in dynamic interleaved paper; do
    seq_run "-np 2 $sched" "${MPIRUN[*]} -np 2" "--schedule $sched --threads 1"
  done
  seq_run "-np 3 paper --threads 2" "${MPIRUN[*]} -np 3" "--schedule paper --threads 2"
  seq_run "-np 3 dynamic" "${MPIRUN[*]} -np 3" "--threads 1"
  # More frames than the ranks keep live at once (three), so frames are dropped and built
  # while others are in flight; and the raw wire, whose bands carry no compression.
  seq_run "-np 2 dynamic, 12 frames" "${MPIRUN[*]} -np 2" "--threads 2 --wire raw" 12
  # Frames of at most two bands on four ranks: every frame has ranks that render none of it.
  mkdir thin
  for f in 1 2 3 4 5 6; do "$BIN" render orbit --size 40x2 --aa 4 --frames $f -q -o thin/$f.pfm; done
  timeout 120 "${MPIRUN[@]}" -np 4 "$BIN" render orbit --size 40x2 --aa 4 --frames 1-6 --threads 1 \
    -q -o thin/s-%d.pfm >thin.log 2>&1
  bad=$(for f in 1 2 3 4 5 6; do cmp -s thin/s-$f.pfm thin/$f.pfm || echo $f; done)
  if [ -z "$bad" ]; then echo "ok: -np 4 dynamic, ranks with no band of a frame"; else
    echo "FAIL: -np 4 on 2-row frames: frames $bad differ"; sed 's/^/  | /' thin.log | tail -3; fail=1; fi
  # A frame that cannot be written stops the job: the frames after it are not written.
  mkdir -p badout/f-3.pfm
  timeout 120 "${MPIRUN[@]}" -np 2 "$BIN" render orbit "${SIZE[@]}" --frames 1-12 --threads 1 \
    --overwrite -q -o badout/f-%d.pfm >badout.log 2>&1
  rc=$?
  if [ $rc -ne 0 ] && [ $rc -ne 124 ] && grep -q "badout/f-3.pfm" badout.log &&
    [ ! -e badout/f-12.pfm ] && cmp -s badout/f-2.pfm ref/2.pfm; then
    echo "ok: a frame that cannot be written stops the sequence"
  else
    echo "FAIL: unwritable frame: exit $rc, $(ls badout | tr '\n' ' ')"; sed 's/^/  | /' badout.log | tail -3; fail=1
  fi
  # A worker that stops answering mid-sequence is caught by rank 0's timeout (2 s here).
  mkdir stop
  ROWTRACE_RANK_TIMEOUT=2 "${MPIRUN[@]}" -x ROWTRACE_RANK_TIMEOUT -np 2 "$BIN" render orbit \
    --size 120x120 --aa 64 --threads 1 --frames 1-60 -q -o stop/f-%d.pfm >stop.log 2>&1 &
  BG=$!
  waited=0
  until [ -e stop/f-2.pfm ] || [ $waited -gt 3000 ]; do sleep 0.02; waited=$((waited + 1)); done
  victim=
  for c in $(pgrep -P $BG); do
    tr '\0' '\n' 2>/dev/null </proc/"$c"/environ | grep -qx "OMPI_COMM_WORLD_RANK=1" && victim=$c
  done
  [ -n "$victim" ] && kill -STOP "$victim"
  n=0
  while kill -0 $BG 2>/dev/null && [ $n -lt 300 ]; do sleep 0.1; n=$((n + 1)); done
  kill -0 $BG 2>/dev/null && kill -9 $BG
  wait $BG
  rc=$?
  BG=
  [ -n "$victim" ] && kill -9 "$victim" 2>/dev/null
  if [ -n "$victim" ] && [ $rc -ne 0 ] && [ $n -lt 300 ] && [ ! -e stop/f-60.pfm ] &&
    grep -q "rank 1 on .* stopped answering" stop.log; then
    echo "ok: a silent worker ends the sequence (exit $rc after $((n / 10)) s)"
  else
    echo "FAIL: silent worker: victim '$victim', exit $rc after $n tenths"; sed 's/^/  | /' stop.log | tail -3; fail=1
  fi
else
  echo "skip: mpirun not installed (sequences under MPI)"
fi

# A mesh of 20k triangles that turns, grows and travels, beside a bouncing sphere: traced
# through Embree instances built once (the report says so), every frame the same alone as
# inside a sequence, on any ranks.
MESH_TOOL=$(dirname "$BIN")/displaced_sphere
if [ -x "$MESH_TOOL" ]; then
  "$MESH_TOOL" 20000 ball.obj >/dev/null
  cat >moving.json <<'JSON'
{
  "name": "moving-mesh", "frames": 4, "fps": 24,
  "camera": {"eye": [0, 2, -6], "look_at": [0, 1, 0], "fov": 45},
  "lights": [{"position": {"keys": [{"frame": 1, "value": [-4, 6, -5]}, {"frame": 4, "value": [4, 6, -5]}]}}],
  "materials": [{"name": "floor", "color": [0.8, 0.8, 0.7]},
                {"name": "clay", "color": [0.9, 0.5, 0.3], "specular": 0.4, "shininess": 20},
                {"name": "glass", "color": [1, 1, 1], "transmission": 0.8, "ior": 1.5}],
  "objects": [
    {"type": "polygon", "material": "floor", "vertices": [[-9, 0, -9], [9, 0, -9], [9, 0, 9], [-9, 0, 9]]},
    {"type": "include", "file": "ball.obj", "transform": {"translate": [0, 1.2, 0]},
     "animate": {"rotate": {"axis": [0.3, 1, 0], "keys": [{"frame": 1, "value": 0}, {"frame": 4, "value": 70}]},
                 "scale": {"keys": [{"frame": 1, "value": 1}, {"frame": 4, "value": 1.3}]},
                 "translate": {"interpolation": "catmull-rom", "keys": [{"frame": 1, "value": [0, 0, 0]},
                               {"frame": 2, "value": [0.5, 0.2, 0.5]}, {"frame": 4, "value": [1, 0, 1]}]}}},
    {"type": "sphere", "center": [-2, 0.6, -1], "radius": 0.6, "material": "glass",
     "animate": {"translate": {"keys": [{"frame": 1, "value": [0, 0, 0]}, {"frame": 4, "value": [0, 1, 0]}]}}}
  ]
}
JSON
  mkdir mref
  for f in 1 2 3 4; do
    "$BIN" render moving.json "${SIZE[@]}" --frames $f -q -o mref/$f.pfm || { echo "FAIL: moving mesh frame $f alone"; fail=1; }
  done
  if cmp -s mref/1.pfm mref/4.pfm; then echo "FAIL: the moving mesh's frames 1 and 4 are the same image"; fail=1; fi
  mesh_run() {  # label, launcher words, extra rowtrace arguments
    local label=$1 launcher=$2 extra=$3 dir f
    dir=$(mktemp -d -p .)
    # shellcheck disable=SC2086
    if ! timeout 120 $launcher "$BIN" render moving.json "${SIZE[@]}" --frames 1-4 $extra -q -o "$dir/f-%d.pfm" --report "$dir/r.json" >"$dir.log" 2>&1; then
      echo "FAIL: $label: exit non-zero"; sed 's/^/  | /' "$dir.log" | tail; fail=1; return
    fi
    if ! python3 -c 'import json,sys; sys.exit(json.load(open(sys.argv[1]))["accel"]!="instances")' "$dir/r.json"; then
      echo "FAIL: $label: not traced through instances: $(head -c 300 "$dir/r.json")"; fail=1; return
    fi
    for f in 1 2 3 4; do
      if ! cmp -s "$dir/f-$f.pfm" mref/$f.pfm; then echo "FAIL: $label: frame $f differs from it alone"; fail=1; return; fi
    done
    echo "ok: $label"
  }
  mesh_run "moving mesh, one process" "" ""
  if command -v mpirun >/dev/null; then
    mesh_run "moving mesh, -np 2 dynamic" "${MPIRUN[*]} -np 2" "--threads 1"
    mesh_run "moving mesh, -np 3 interleaved --threads 2" "${MPIRUN[*]} -np 3" "--schedule interleaved --threads 2"
  fi
else
  echo "skip: no $MESH_TOOL (the moving mesh)"
fi

# The report: one entry a frame, with times, and totals.
"$BIN" render orbit "${SIZE[@]}" --frames 2-4 -q -o rep-%d.png --report rep.json
if python3 -c 'import json,sys; r=json.load(open("rep.json")); f=r["frames"]
sys.exit(not ([x["frame"] for x in f]==[2,3,4] and all(x["render_seconds"]>0 for x in f) and r["totals"]["frames"]==3))'; then
  echo "ok: report with per-frame times"
else
  echo "FAIL: report: $(head -c 400 rep.json)"; fail=1
fi

# --profile: one CSV a frame through a pattern, as the simulator reads them.
"$BIN" render orbit "${SIZE[@]}" --frames 2-3 -q --no-image --profile prof-%d.csv
if [ "$(grep -c '^[0-9]' prof-2.csv)" -ge 27 ] && [ -s prof-3.csv ] && [ ! -e prof-1.csv ]; then
  echo "ok: --profile pattern"
else
  echo "FAIL: --profile pattern: $(ls prof-* 2>&1)"; fail=1
fi
expect_exit2 "--profile without a pattern" "many frames need a pattern such as prof-%04d.csv" \
  render orbit --frames 1-2 --no-image --profile prof.csv

# --resume skips the frames the frame log records, whatever files are there.
mkdir res
"$BIN" render orbit "${SIZE[@]}" --frames 1-3 -q -o res/f-%d.pfm --checkpoint res/j
rm res/f-2.pfm
"$BIN" render orbit "${SIZE[@]}" --frames 1-5 -q -o res/f-%d.pfm --checkpoint res/j --resume --report res/r.json
if [ ! -e res/f-2.pfm ] && cmp -s res/f-4.pfm ref/4.pfm && cmp -s res/f-5.pfm ref/5.pfm &&
  python3 -c 'import json,sys; sys.exit(json.load(open("res/r.json"))["totals"]["frames"]!=2)'; then
  echo "ok: --resume renders only the frames the log lacks"
else
  echo "FAIL: --resume by the frame log"; fail=1
fi
expect_exit2 "--resume with other settings" "was written for another scene" \
  render orbit --size 48x27 --aa 1 --frames 1-5 -o res/f-%d.pfm --checkpoint res/j --resume

# A sequence killed in its second frame resumes from that frame's journalled rows.
LONG=(render orbit --size 120x120 --aa 144 --threads 1 --frames 1-2)
"$BIN" "${LONG[@]}" -q -o full-%d.pfm || { echo "FAIL: uninterrupted long sequence"; exit 1; }
mkdir kill
"$BIN" "${LONG[@]}" -q -o kill/f-%d.pfm --checkpoint kill/j &
BG=$!
RECORD=$((16 + 120 * 13))
waited=0
until grep -q "done 1" kill/j.frames 2>/dev/null && [ "$(stat -c %s kill/j 2>/dev/null || echo 0)" -gt $((300 + 10 * RECORD)) ]; do
  sleep 0.02
  waited=$((waited + 1))
  [ $waited -gt 3000 ] && { echo "FAIL: frame 2 journalled no rows in 60 s"; break; }
done
kill -9 $BG
wait $BG 2>/dev/null
BG=
if [ -e kill/f-2.pfm ]; then
  echo "skip: the second frame finished before it could be interrupted"
else
  "$BIN" "${LONG[@]}" -q -o kill/f-%d.pfm --checkpoint kill/j --resume --report kill/r.json
  if cmp -s kill/f-1.pfm full-1.pfm && cmp -s kill/f-2.pfm full-2.pfm &&
    python3 -c 'import json,sys; f=json.load(open("kill/r.json"))["frames"]
sys.exit(not (len(f)==1 and f[0]["frame"]==2 and f[0]["resumed_rows"]>=10))'; then
    echo "ok: a half-done frame resumes from its rows"
  else
    echo "FAIL: resume of a half-done frame"; fail=1
  fi
fi

# Videos.
if command -v ffmpeg >/dev/null && command -v ffprobe >/dev/null; then
  for ext in mp4 webm; do
    "$BIN" render orbit --size 47x27 --frames 1-6 -q -o v.$ext
    n=$(ffprobe -v error -count_frames -show_entries stream=nb_read_frames -of csv=p=0 v.$ext)
    if [ "$n" = 6 ]; then echo "ok: .$ext video of 6 frames"; else echo "FAIL: .$ext has '$n' frames"; fail=1; fi
  done
  expect_exit2 "an existing video" "v.mp4 exists; --overwrite replaces it" render orbit --frames 1-2 -o v.mp4
  expect_exit2 "a video under --checkpoint" "a video cannot be resumed" \
    render orbit --frames 1-2 -o w.mp4 --checkpoint wj
else
  echo "skip: ffmpeg not installed (videos)"
fi
# A PATH with the shell's tools but no ffmpeg.
mkdir nobin
for tool in grep cat wc sed; do ln -s "$(command -v $tool)" nobin/$tool; done
PATH=$WORK/nobin expect_exit2 "no encoder" "needs the ffmpeg program" render orbit --frames 1-2 -o nov.mp4
[ -e nov.mp4 ] || [ -e nov.mp4.part ] && { echo "FAIL: a refused video left a file"; fail=1; }

exit $fail
