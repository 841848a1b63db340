#!/usr/bin/env bash
# Bad input gets one plain line on stderr, exit code 2, and no output file; good input
# keeps stdout clean.
set -u
rowtrace=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0

expect_usage_error() {  # description, pattern the message must contain, args...
  local what=$1 pattern=$2
  shift 2
  "$rowtrace" "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  local lines
  lines=$(wc -l <"$tmp/stderr")
  if [[ $rc -ne 2 ]]; then echo "FAIL $what: exit $rc, want 2"; fail=1; fi
  if [[ $lines -ne 1 ]]; then echo "FAIL $what: $lines lines on stderr, want 1:"; cat "$tmp/stderr"; fail=1; fi
  if ! grep -q -- "$pattern" "$tmp/stderr"; then echo "FAIL $what: message lacks '$pattern':"; cat "$tmp/stderr"; fail=1; fi
  if [[ -s $tmp/stdout ]]; then echo "FAIL $what: wrote to stdout"; fail=1; fi
  if compgen -G "$tmp/out*" >/dev/null; then echo "FAIL $what: left an output file:"; ls "$tmp"; fail=1; fi
}

expect_usage_error "aa not square" "perfect square" render whitted --aa 3 -o "$tmp/out.png"
expect_usage_error "aa-max not square" "--aa-max: must be a perfect square" render whitted --aa-max 10 -o "$tmp/out.png"
expect_usage_error "aa-min without aa-max" "--aa-min" render whitted --aa-min 4 -o "$tmp/out.png"
expect_usage_error "aa-threshold without aa-max" "--aa-threshold" render whitted --aa-threshold 2 -o "$tmp/out.png"
expect_usage_error "aa-min over aa-max" "--aa-min: 25 is more than --aa-max 16" render whitted --aa-max 16 --aa-min 25 \
  -o "$tmp/out.png"
expect_usage_error "aa with aa-max" "--aa" render whitted --aa 4 --aa-max 16 -o "$tmp/out.png"
expect_usage_error "zero size" "--size" render whitted --size 0x10 -o "$tmp/out.png"
expect_usage_error "huge size" "32768" render whitted --size 40000x10 -o "$tmp/out.png"
expect_usage_error "garbage size" "--size" render whitted --size 10by10 -o "$tmp/out.png"
expect_usage_error "negative depth" "--depth" render whitted --depth -3 -o "$tmp/out.png"
expect_usage_error "depth -1" "--depth" render whitted --depth -1 -o "$tmp/out.png"
expect_usage_error "no threads" "--threads" render whitted --threads 0 -o "$tmp/out.png"
expect_usage_error "negative seed" "--seed" render whitted --seed -1 -o "$tmp/out.png"
expect_usage_error "seed over 32 bits" "--seed" render whitted --seed 99999999999999 -o "$tmp/out.png"
expect_usage_error "unknown option" "--frobnicate" render whitted --frobnicate -o "$tmp/out.png"
expect_usage_error "missing folder" "does not exist" render whitted -o "$tmp/nowhere/out.png"
expect_usage_error "unknown extension" "unknown image extension" render whitted -o "$tmp/out.jpg"
expect_usage_error "unknown scene" "unknown scene" render nosuchscene -o "$tmp/out.png"
expect_usage_error "missing file" "missing.nff" render "$tmp/missing.nff" -o "$tmp/out.png"
expect_usage_error "bad step" "--step" render whitted --step 40 -o "$tmp/out.png"
expect_usage_error "bad koef" "--koef" render whitted --koef 300 -o "$tmp/out.png"
expect_usage_error "bad threshold" "--threshold" render whitted --threshold 300 -o "$tmp/out.png"
expect_usage_error "bad interp" "--interp" render whitted --interp diagonal -o "$tmp/out.png"
expect_usage_error "bad intersector" "--intersector" render whitted --intersector bvh -o "$tmp/out.png"
expect_usage_error "bad schedule" "--schedule" render whitted --schedule nonsense -o "$tmp/out.png"
expect_usage_error "resume without journal" "--checkpoint" render whitted --resume -o "$tmp/out.png"
expect_usage_error "sphereflake depth" "depth" render sphereflake:x -o "$tmp/out.png"
expect_usage_error "sphereflake depth with a blank" "not ' 3'" render "sphereflake: 3" -o "$tmp/out.png"
expect_usage_error "sphereflake depth with a sign twice" "not '+-3'" render "sphereflake:+-3" -o "$tmp/out.png"
# Lights whose colours add up past what a float can sum would turn pixels black.
cat >"$tmp/bright.json" <<'JSON'
{"camera": {"eye": [0, 0, -5], "look_at": [0, 0, 0]},
 "lights": [{"position": [0, 5, -5], "color": [6e17, 1, 1]}, {"position": [5, 5, -5], "color": [6e17, 1, 1]}],
 "materials": [{"name": "m"}], "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}]}
JSON
expect_usage_error "lights too bright to add up" "lights' colours add up to 1.2e+18 by light 1" \
  render "$tmp/bright.json" -o "$tmp/out.png"
sed -i 's/6e17/3e38/' "$tmp/bright.json"
expect_usage_error "a light too bright" "bright.json:2:.*color.*1e+18" render "$tmp/bright.json" -o "$tmp/out.png"
expect_usage_error "misspelt subcommand" "unknown subcommand 'rendr'; did you mean 'render'?" rendr whitted
expect_usage_error "no subcommand" "subcommand" 
echo '{"camera": ' >"$tmp/broken.json"
expect_usage_error "malformed json" "broken.json:" render "$tmp/broken.json" -o "$tmp/out.png"

# Good runs: stdout carries only what was asked for.
if ! "$rowtrace" render whitted --size 32x24 --quiet -o "$tmp/ok.png" >"$tmp/stdout" 2>"$tmp/stderr"; then
  echo "FAIL small render"; cat "$tmp/stderr"; fail=1
fi
[[ -s $tmp/stdout || -s $tmp/stderr ]] && { echo "FAIL --quiet render printed something"; fail=1; }
[[ -s $tmp/ok.png ]] || { echo "FAIL no image written"; fail=1; }
"$rowtrace" scenes | grep -q '^whitted ' || { echo "FAIL scenes lacks whitted"; fail=1; }
[[ $("$rowtrace" scenes | wc -l) -ge 4 ]] || { echo "FAIL scenes lists fewer than 4"; fail=1; }
"$rowtrace" info | grep -q '^embree *3\.' || { echo "FAIL info lacks embree version"; fail=1; }
"$rowtrace" render --help | grep -q -- '--aa' || { echo "FAIL render --help lacks --aa"; fail=1; }

# whitted takes the flat intersector; forced through Embree it must give the same picture
# up to float rounding, and each report must say which intersector ran.
"$rowtrace" render whitted --size 96x64 --aa 4 --quiet -o "$tmp/flat.png" --report "$tmp/flat.json"
"$rowtrace" render whitted --size 96x64 --aa 4 --quiet --intersector embree -o "$tmp/bvh.png" --report "$tmp/bvh.json"
grep -q '"intersector": *"flat"' "$tmp/flat.json" || { echo "FAIL whitted did not take the flat intersector"; fail=1; }
grep -q '"intersector": *"embree"' "$tmp/bvh.json" || { echo "FAIL --intersector embree was not used"; fail=1; }
"$rowtrace" compare "$tmp/flat.png" "$tmp/bvh.png" --min-psnr 60 >/dev/null ||
  { echo "FAIL flat and Embree images differ by more than rounding"; fail=1; }

# Without -o the image is SCENE.png in the current folder, and stderr says where; a file
# already there is replaced only with a line saying so.
mkdir "$tmp/here" && cd "$tmp/here" || exit 1
"$rowtrace" render whitted --size 16x12 >stdout 2>stderr || { echo "FAIL render without -o"; cat stderr; fail=1; }
[[ -s whitted.png ]] || { echo "FAIL render without -o left no whitted.png"; ls; fail=1; }
grep -q "whitted.png" stderr || { echo "FAIL render without -o did not say where the image went"; cat stderr; fail=1; }
grep -q "replacing" stderr && { echo "FAIL a first render claimed to replace a file"; fail=1; }
"$rowtrace" render whitted --size 16x12 --quiet 2>stderr || fail=1
grep -q "replacing whitted.png" stderr || { echo "FAIL replaced whitted.png without saying so:"; cat stderr; fail=1; }
"$rowtrace" render sphereflake:1 --size 8x8 -q && [[ -s sphereflake-1.png ]] || { echo "FAIL no sphereflake-1.png"; fail=1; }
"$rowtrace" render "$2/scenes/spd/balls-2.nff" --size 8x8 -q && [[ -s balls-2.png ]] || { echo "FAIL no balls-2.png"; fail=1; }
rm -f ./*.png
"$rowtrace" render whitted --size 8x8 -q --no-image --report r.json || fail=1
compgen -G "*.png" >/dev/null && { echo "FAIL --no-image wrote an image"; fail=1; }
expect_usage_error "--no-image with -o" "--no-image" render whitted --no-image -o "$tmp/out.png"
cd "$tmp" || exit 1

# More threads than the pool can run: said, and the render runs with what it can have.
"$rowtrace" render whitted --size 8x8 --threads 4096 -q --no-image --report "$tmp/threads.json" 2>"$tmp/stderr" ||
  { echo "FAIL --threads 4096 was refused"; fail=1; }
grep -q "^warning: --threads 4096: this host runs at most [0-9]* threads" "$tmp/stderr" ||
  { echo "FAIL --threads 4096 was capped without a word:"; cat "$tmp/stderr"; fail=1; }
python3 -c 'import json,sys; t=json.load(open(sys.argv[1]))["threads"]; sys.exit(0 if 2 <= t < 4096 else 1)' \
  "$tmp/threads.json" || { echo "FAIL the report's threads after the cap"; fail=1; }

# A deep tree that branches on (imbalance's rays multiply 1.37x a level, and --min-weight 0
# cuts none) runs for hours: the estimate comes before the render, within seconds. The
# render itself is not waited for. The default cut-off at depth 30 gets no such warning.
timeout 20 "$rowtrace" render imbalance --depth 64 --min-weight 0 -q --no-image 2>"$tmp/stderr" &
deep=$!
for _ in $(seq 150); do grep -q "warning: --depth 64" "$tmp/stderr" && break; sleep 0.1; done
kill "$deep" 2>/dev/null; wait "$deep" 2>/dev/null
grep -Eq "^warning: --depth 64: .* multiply 1\.[0-9]+x a level.* [0-9.e+]+ days on" "$tmp/stderr" ||
  { echo "FAIL no estimate before an endless render:"; cat "$tmp/stderr"; fail=1; }
"$rowtrace" render imbalance --depth 30 --size 32x32 -q --no-image 2>"$tmp/stderr" || fail=1
[[ -s $tmp/stderr ]] && { echo "FAIL --depth 30 with the default cut-off warned:"; cat "$tmp/stderr"; fail=1; }

# A triangle of no area in a JSON mesh is left out with a warning at its line, as the OBJ and
# NFF readers do, and refused with --strict.
cat >"$tmp/flat.json" <<'JSON'
{"camera": {"eye": [0, 0, -5], "look_at": [0, 0, 0]},
 "lights": [{"position": [0, 5, -5]}], "materials": [{"name": "m"}],
 "objects": [{"type": "mesh", "material": "m", "vertices": [[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 1, 0]],
              "faces": [[0, 1, 3],
                        [0, 1, 2]]}]}
JSON
"$rowtrace" render "$tmp/flat.json" --size 8x8 -q -o "$tmp/flat.png" 2>"$tmp/stderr" || { echo "FAIL flat triangle refused"; fail=1; }
grep -q "^warning: .*flat.json:5:25: skipped 1 triangle of zero area" "$tmp/stderr" ||
  { echo "FAIL a collinear JSON triangle was not named:"; cat "$tmp/stderr"; fail=1; }
expect_usage_error "a collinear triangle with --strict" "flat.json:5:25: faces\[1\] has no area" \
  render "$tmp/flat.json" --strict -o "$tmp/out.png"

# A render whose own buffers cannot fit is refused before it starts, exit 1, one line with
# both figures, no file: under an address-space limit, under a cgroup's limit (how Slurm's
# --mem holds a job) where this machine lets a test make one, and against the machine itself
# where it has less free memory than the render needs.
expect_out_of_memory() {  # label, what the line must name, then the command
  local what=$1 pattern=$2
  shift 2
  local t0=$SECONDS
  "$@" >"$tmp/stdout" 2>"$tmp/stderr"
  local rc=$?
  if [[ $rc -ne 1 || $(wc -l <"$tmp/stderr") -ne 1 ]] ||
    ! grep -Eq "^error: out of memory: this render needs at least [0-9.]+ [GM]B .*$pattern.* leaves [0-9.]+ [GMk]B$" "$tmp/stderr"; then
    echo "FAIL $what: exit $rc, not a one-line refusal naming $pattern:"; cat "$tmp/stderr"; fail=1
  elif compgen -G "$tmp/out*" >/dev/null; then
    echo "FAIL $what: left a file"; ls "$tmp"; fail=1
  elif ((SECONDS - t0 > 10)); then
    echo "FAIL $what: took $((SECONDS - t0)) s to refuse"; fail=1
  fi
}
# AddressSanitizer reserves terabytes of shadow address space, which no ulimit -v allows.
if "$rowtrace" info | grep -q '^build .*sanitizers'; then
  echo "note: a sanitizer build cannot run under ulimit -v; the address-space limit is not tried"
else
  (ulimit -v 1500000 && expect_out_of_memory "ulimit -v" "RLIMIT_AS" \
    "$rowtrace" render whitted --size 16000x16000 -o "$tmp/out.pfm" && exit $fail) || fail=1
fi
group=/sys/fs/cgroup/memory/rowtrace-test-$$
if mkdir "$group" 2>/dev/null && echo 300000000 >"$group/memory.limit_in_bytes" 2>/dev/null; then
  sh -c 'echo $$ >"$1/cgroup.procs" && shift && exec "$@"' sh "$group" bash -c "$(declare -f expect_out_of_memory)
    tmp=$tmp; fail=0; expect_out_of_memory 'a cgroup of 300 MB' 'memory.limit_in_bytes' \
    '$rowtrace' render whitted --size 8000x8000 -o '$tmp/out.pfm'; exit \$fail" || fail=1
  rmdir "$group"
else
  rmdir "$group" 2>/dev/null
  echo "note: no cgroup of this test's own here; the cgroup limit is not tried"
fi
free_kb=$(awk '/^(MemAvailable|SwapFree):/ {s += $2} END {print s}' /proc/meminfo)
# 32768x32768 with a journal and a map: 25 bytes a pixel at the least, 27 GB.
if ((free_kb < 26000000)); then
  expect_out_of_memory "larger than the machine" "MemAvailable" "$rowtrace" render whitted \
    --size 32768x32768 --checkpoint "$tmp/out.journal" --traced-map "$tmp/out-map.png" -o "$tmp/out.png"
else
  echo "note: this machine has $((free_kb / 1000000)) GB free: a render larger than it is not tried"
fi

# A repeated option takes its last value, so a script's defaults can be overridden.
"$rowtrace" render whitted --size 8x8 --aa 9 --size 12x10 --aa 4 -q --no-image --report "$tmp/last.json" ||
  { echo "FAIL repeated options were refused"; fail=1; }
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if (j["width"], j["height"], j["aa"]) == (12, 10, 4) else 1)' \
  "$tmp/last.json" || { echo "FAIL the last of repeated options did not win"; fail=1; }

# Copies started by srun without an MPI process manager would each render the whole
# frame: they are refused, the first says why, and none writes the file.
SLURM_STEP_NUM_TASKS=2 SLURM_PROCID=0 expect_usage_error "bare srun, task 0" "srun --mpi=pmix" render whitted \
  --size 8x8 -o "$tmp/out.png"
SLURM_STEP_NUM_TASKS=2 SLURM_PROCID=1 "$rowtrace" render whitted --size 8x8 -o "$tmp/out.png" 2>"$tmp/stderr"
rc=$?
if [[ $rc -ne 2 || -s $tmp/stderr || -e $tmp/out.png ]]; then echo "FAIL bare srun, task 1: exit $rc, or it spoke or wrote"; fail=1; fi
SLURM_STEP_NUM_TASKS=2 PMI_RANK=0 PMI_SIZE=2 expect_usage_error "srun --mpi=pmi2" "pmix" render whitted --size 8x8 \
  -o "$tmp/out.png"
PMI_SIZE=3 expect_usage_error "a launcher MPI does not see" "MPI sees 1" render whitted --size 8x8 -o "$tmp/out.png"
SLURM_STEP_NUM_TASKS=1 "$rowtrace" render whitted --size 8x8 -q -o "$tmp/one.png" || { echo "FAIL srun -n 1 was refused"; fail=1; }

# Threads follow the CPUs this process may run on.
if command -v taskset >/dev/null; then
  taskset -c 0 "$rowtrace" render whitted --size 16x16 -q --no-image --report "$tmp/taskset.json" || fail=1
  python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); sys.exit(0 if (j["threads"], j["cpus_allowed"]) == (1, 1) else 1)' \
    "$tmp/taskset.json" || { echo "FAIL taskset -c 0 did not give 1 thread:"; cat "$tmp/taskset.json"; fail=1; }
fi

# Shipped scenes by name: the source tree's from a build, the installed ones when
# installed (tests/install.sh).
"$rowtrace" render teapot-3 --size 8x8 -q -o "$tmp/by-name.png" || { echo "FAIL render teapot-3 by name"; fail=1; }
"$rowtrace" scenes | grep -q '^teapot-3 .*scenes/spd/teapot-3.nff$' || { echo "FAIL scenes lacks teapot-3"; fail=1; }

# The report splits the load into parse, broadcast (none in one process) and BVH build,
# and gives the peak memory.
"$rowtrace" render pyramid --size 16x12 -q --no-image --report "$tmp/parts.json" 2>/dev/null ||
  { echo "FAIL render pyramid for the load's parts"; fail=1; }
python3 -c 'import json,sys; j=json.load(open(sys.argv[1])); s=j["seconds"]
sys.exit(0 if s["parse"] > 0 and s["broadcast"] == 0 and s["build"] > 0 and s["parse"] + s["build"] <= s["load"]
         and 1 < j["peak_memory_mb"] < 4096 and j["scene_bytes"] == 0 else 1)' "$tmp/parts.json" ||
  { echo "FAIL the report's load parts or peak memory:"; cat "$tmp/parts.json"; fail=1; }

# Tachyon's habits: -res W H -format ppm -o FILE is --size WxH into a PPM; without -o,
# --format names the default file's extension; a -format that disagrees with -o's
# extension, or one rowtrace does not write, is exit 2 with no file.
"$rowtrace" render pyramid -res 10 6 -aasamples 3 -format PPM -q -o "$tmp/tachyon.ppm" &&
  [[ $(head -c 9 "$tmp/tachyon.ppm" | tr '\n' ' ') == "P6 10 6 2" ]] ||
  { echo "FAIL Tachyon's -res and -format"; fail=1; }
(cd "$tmp" && "$rowtrace" render pyramid --size 4x4 --format ppm -q && [[ -s pyramid.ppm && ! -e pyramid.png ]]) ||
  { echo "FAIL --format ppm without -o writes pyramid.ppm"; fail=1; }
for bad in "--format ppm -o $tmp/mismatch.png" "-format TGA -o $tmp/mismatch.png" "-res 8 -o $tmp/mismatch.png"; do
  # shellcheck disable=SC2086
  "$rowtrace" render pyramid --size 4x4 -q $bad 2>"$tmp/err"
  rc=$?
  [[ $rc == 2 && ! -e $tmp/mismatch.png && $(wc -l <"$tmp/err") == 1 ]] ||
    { echo "FAIL '$bad': exit $rc, $(cat "$tmp/err")"; fail=1; }
done

# --koef is the paper's name for --threshold: the same image, and not the image of another value.
for t in "--koef 12" "--threshold 12" "--threshold 0"; do
  # shellcheck disable=SC2086
  "$rowtrace" render whitted --size 60x40 --step 3 --similar color $t -q -o "$tmp/t${t// /}.pfm" || fail=1
done
cmp -s "$tmp/t--koef12.pfm" "$tmp/t--threshold12.pfm" || { echo "FAIL --koef 12 and --threshold 12 differ"; fail=1; }
cmp -s "$tmp/t--threshold12.pfm" "$tmp/t--threshold0.pfm" && { echo "FAIL --threshold 12 and 0 give one image"; fail=1; }

# An OBJ whose MTL file is missing renders with one warning naming the line; --strict
# refuses it there, with exit 2 and no image.
printf 'mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n' >"$tmp/lax.obj"
"$rowtrace" render "$tmp/lax.obj" --size 16x12 -q -o "$tmp/lax.png" 2>"$tmp/stderr" ||
  { echo "FAIL an OBJ with a missing MTL file was refused"; cat "$tmp/stderr"; fail=1; }
grep -q "^warning: $tmp/lax.obj:1: mtllib 'gone.mtl': no such file" "$tmp/stderr" ||
  { echo "FAIL no warning at the mtllib line:"; cat "$tmp/stderr"; fail=1; }
"$rowtrace" render "$tmp/lax.obj" --size 16x12 -q --strict -o "$tmp/strict.png" 2>"$tmp/stderr"
rc=$?
[[ $rc == 2 && ! -e $tmp/strict.png ]] && grep -q "^error: $tmp/lax.obj:1: .*(an error with --strict)" "$tmp/stderr" ||
  { echo "FAIL --strict: exit $rc, $(cat "$tmp/stderr")"; fail=1; }

# No file may be two of a run's files: one would silently take the other's place.
expect_usage_error "-o is --traced-map" "--traced-map $tmp/out.png: the same file as -o" render whitted --size 8x8 \
  -o "$tmp/out.png" --traced-map "$tmp/out.png"
expect_usage_error "-o is --report" "--report $tmp/./out.png: the same file as -o $tmp/out.png" render whitted \
  --size 8x8 -o "$tmp/out.png" --report "$tmp/./out.png"
expect_usage_error "--report is --profile" "--profile $tmp/out.json: the same file as --report" render whitted \
  --size 8x8 --no-image --report "$tmp/out.json" --profile "$tmp/out.json"
expect_usage_error "-o is --checkpoint" "--checkpoint $tmp/out.png: the same file as -o" render whitted --size 8x8 \
  -o "$tmp/out.png" --checkpoint "$tmp/out.png"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' >"$tmp/mine.obj"
cp "$tmp/mine.obj" "$tmp/mine.bak"
ln -s mine.obj "$tmp/link.obj"
expect_usage_error "--report is the scene" "--report $tmp/link.obj: the same file as the scene" render \
  "$tmp/mine.obj" --size 8x8 --no-image --report "$tmp/link.obj"
cmp -s "$tmp/mine.obj" "$tmp/mine.bak" || { echo "FAIL the scene file was overwritten"; fail=1; }
expect_usage_error "a frame is --report" "-o $tmp/out-1.png: the same file as --report" render orbit --size 8x8 \
  --frames 1-2 -o "$tmp/out-%d.png" --report "$tmp/out-1.png"
# An empty file name is an error, not the default (`-o "$OUT"` with OUT unset).
for option in -o --checkpoint --report --profile --traced-map; do
  expect_usage_error "empty $option" ": an empty file name" render whitted --size 8x8 "$option" ""
done
[[ -e whitted.png ]] && { echo "FAIL an empty -o wrote whitted.png"; fail=1; rm -f whitted.png; }
# A PFM whose values are not finite, or whose scale is 0, is refused by compare.
printf 'PF\n2 1\n-1\n' >"$tmp/nan.pfm"
python3 -c "import struct, sys; sys.stdout.buffer.write(struct.pack('<6f', 0, 0, 0, float('nan'), 0, 0))" >>"$tmp/nan.pfm"
expect_usage_error "compare a NaN pixel" "nan.pfm: pixel (1, 0) is not finite" compare "$tmp/nan.pfm" "$tmp/nan.pfm"
printf 'PF\n1 1\n0\n\0\0\0\0\0\0\0\0\0\0\0\0' >"$tmp/zero.pfm"
expect_usage_error "PFM scale 0" "zero.pfm: PFM scale must be a non-zero number" compare "$tmp/zero.pfm" "$tmp/zero.pfm"

# A journal is checked before it is read: a device named by --checkpoint --resume was read
# until memory ran out. One written by another build (whose image may differ) is refused.
expect_usage_error "--resume from a device" "/dev/zero is not a rowtrace journal: not a plain file" render \
  whitted --size 16x16 --checkpoint /dev/zero --resume -o "$tmp/out.png"
"$rowtrace" render whitted --size 16x16 -q -o "$tmp/j.png" --checkpoint "$tmp/j.journal" || fail=1
sed -i '3s/ build=[0-9a-f]*/ build=0123456789abcdef/' "$tmp/j.journal"
expect_usage_error "--resume from another build" "journal: .* build=0123456789abcdef; now: .* build=" render \
  whitted --size 16x16 --checkpoint "$tmp/j.journal" --resume -o "$tmp/out.png"

# An output that is one of the files the scene reads (a texture, an include) is refused
# before anything is written; before, each of these replaced the file and exited 0.
"$rowtrace" render whitted --size 8x8 -q -o "$tmp/wood.png" || fail=1
cp "$tmp/wood.png" "$tmp/wood.bak"
printf 'f 1 1 1 1 0 0 0 0\ns 3 0 0 1\n' >"$tmp/inc.nff"
cp "$tmp/inc.nff" "$tmp/inc.bak"
cat >"$tmp/textured.json" <<'EOF'
{"camera": {"eye": [0, 0, -5], "look_at": [0, 0, 0]}, "lights": [{"position": [0, 5, -5]}],
 "materials": [{"name": "t", "image": {"file": "wood.png"}}],
 "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "t"},
             {"type": "include", "file": "inc.nff"}]}
EOF
for option in -o --checkpoint --report --profile --traced-map; do
  [[ $option == -o ]] && other=() || other=(-o "$tmp/out.png")
  expect_usage_error "$option is a texture" "$option $tmp/wood.png: a file the scene reads" render \
    "$tmp/textured.json" --size 8x8 "${other[@]}" "$option" "$tmp/wood.png"
done
expect_usage_error "--report is an include" "--report $tmp/./inc.nff: a file the scene reads ($tmp/inc.nff)" \
  render "$tmp/textured.json" --size 8x8 -o "$tmp/out.png" --report "$tmp/./inc.nff"
cmp -s "$tmp/wood.png" "$tmp/wood.bak" && cmp -s "$tmp/inc.nff" "$tmp/inc.bak" ||
  { echo "FAIL a file the scene reads was overwritten"; fail=1; }

# A scene that leaves the range of coordinates rowtrace renders, at some frame: refused at
# load, before any frame is written (before, such frames rendered wrong with exit 0).
cat >"$tmp/grows.json" <<'EOF'
{"frames": 3, "camera": {"eye": [0, 2, -8], "look_at": [0, 0, 0]},
 "lights": [{"position": [5, 5, -5]}], "materials": [{"name": "m"}],
 "objects": [{"type": "sphere", "center": [10, 0, 0], "radius": 10, "material": "m",
              "animate": {"scale": {"keys": [{"frame": 1, "value": 1}, {"frame": 3, "value": 1e38}]}}}]}
EOF
expect_usage_error "an object grows beyond the range" "grows.json:4:26: frame 2: the object moves beyond +-1e12" \
  render "$tmp/grows.json" --size 8x8 -o "$tmp/out-%d.png"
printf 'v 0 0 0\nv 1 0 0\nv 0 3e12 0\nf 1 2 3\n' >"$tmp/far.obj"
expect_usage_error "an OBJ vertex beyond the range" "far.obj:3: vertex lies beyond +-1e12" render "$tmp/far.obj" \
  --size 8x8 -o "$tmp/out.png"
"$rowtrace" render whitted --size 8x8 -q -o "$tmp/a.png" || fail=1
expect_usage_error "--diff is A" "--diff $tmp/a.png: the same file as the image" compare "$tmp/a.png" "$tmp/a.png" \
  --diff "$tmp/a.png"
[[ -s $tmp/a.png ]] || { echo "FAIL compare --diff overwrote its reference"; fail=1; }

# A report to a device or a pipe is written into it; a link to a file stays a link. (Own
# device nodes, so that no failure here could replace the system's.)
ln -s /proc/self/fd/1 "$tmp/to-stdout"
"$rowtrace" render whitted --size 8x8 -q --no-image --report "$tmp/to-stdout" | cat >"$tmp/report.json"
python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$tmp/report.json" && [[ -L $tmp/to-stdout ]] ||
  { echo "FAIL --report through a link to stdout"; fail=1; }
if mknod "$tmp/null" c 1 3 2>/dev/null && mknod "$tmp/full" c 1 7 2>/dev/null; then
  "$rowtrace" render whitted --size 8x8 -q --no-image --report "$tmp/null" --profile "$tmp/null" ||
    { echo "FAIL --report and --profile to a null device"; fail=1; }
  "$rowtrace" render whitted --size 8x8 -q --no-image --report "$tmp/full" 2>"$tmp/stderr"
  rc=$?
  [[ $rc == 1 && $(wc -l <"$tmp/stderr") == 1 ]] && grep -q "full: cannot write: No space" "$tmp/stderr" ||
    { echo "FAIL --report to a full device: exit $rc, $(cat "$tmp/stderr")"; fail=1; }
  [[ -c $tmp/null && -c $tmp/full ]] || { echo "FAIL a device was replaced by a file"; ls -l "$tmp"; fail=1; }
  rm -f "$tmp/null" "$tmp/full"
fi
ln -s target.json "$tmp/report-link.json"
"$rowtrace" render whitted --size 8x8 -q --no-image --report "$tmp/report-link.json" || fail=1
[[ -L $tmp/report-link.json && -s $tmp/target.json ]] ||
  { echo "FAIL a report through a link replaced the link"; ls -l "$tmp"; fail=1; }

# A render ended by SIGTERM or SIGINT (scancel, a time limit, Ctrl-C) leaves no partial
# file, and its status says which signal ended it.
mkdir "$tmp/cut"
for sig in TERM INT; do
  # Not `&`: a script's background job starts with SIGINT ignored.
  timeout --preserve-status -s $sig 1.5 "$rowtrace" render whitted --size 4000x4000 --aa 16 -q -o "$tmp/cut/big.exr"
  rc=$?
  want=$((128 + $(kill -l $sig)))
  [[ $rc == "$want" ]] || { echo "FAIL SIG$sig: exit $rc, want $want"; fail=1; }
  [[ -z $(ls -A "$tmp/cut") ]] || { echo "FAIL SIG$sig left files:"; ls -la "$tmp/cut"; fail=1; }
done
# A video is written from its first frame on: stopped halfway, its .part must go too.
if command -v ffmpeg >/dev/null; then
  timeout --preserve-status -s TERM 2 "$rowtrace" render orbit --size 320x180 --aa 4 --threads 1 -q \
    -o "$tmp/cut/orbit.mp4"
  rc=$?
  [[ $rc == 143 && -z $(ls -A "$tmp/cut") ]] ||
    { echo "FAIL SIGTERM during a video: exit $rc, files:"; ls -la "$tmp/cut"; fail=1; }
fi

# simulate --plot: one line for a name matplotlib cannot draw or a folder that is not there.
"$rowtrace" render whitted --size 32x24 -q --no-image --profile "$tmp/p.csv" || fail=1
expect_usage_error "plot extension" "--plot $tmp/out.txt: expected a .png, .svg or .pdf" simulate \
  --profile "$tmp/p.csv" --workers 2 --plot "$tmp/out.txt"
expect_usage_error "plot folder" "does not exist" simulate --profile "$tmp/p.csv" --workers 2 \
  --plot "$tmp/nowhere/out.png"
printf '# width=64 wire=raw\nband,first_row,rows,seconds,bytes\n0,0,1,1e308,47\n1,1,1,1e308,47\n' >"$tmp/huge.csv"
expect_usage_error "profile that overflows" "huge.csv: the bands' seconds add up" simulate --profile "$tmp/huge.csv" \
  --workers 2

# A file that is not a PNG: one line, libpng's reason in it.
head -c 100 "$tmp/a.png" >"$tmp/cut.png"
expect_usage_error "truncated png" "cut.png: not a valid PNG file (libpng:" compare "$tmp/a.png" "$tmp/cut.png"

# OBJ garbage and bad numbers are errors at their line; an unknown statement is a warning.
printf 'hello world\n' >"$tmp/text.obj"
expect_usage_error "text as OBJ" "text.obj:1: not an OBJ file" render "$tmp/text.obj" --size 8x8 -o "$tmp/out.png"
cp "$tmp/a.png" "$tmp/png.obj"
expect_usage_error "PNG as OBJ" "png.obj:[0-9]*: not OBJ text" render "$tmp/png.obj" --size 8x8 -o "$tmp/out.png"
printf 'v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n' >"$tmp/nan.obj"
expect_usage_error "nan vertex" "nan.obj:3: vertex has a non-finite coordinate 'nan'" render "$tmp/nan.obj" --size 8x8 \
  -o "$tmp/out.png"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 abc\nf 1 2 3\n' >"$tmp/abc.obj"
expect_usage_error "malformed vertex" "abc.obj:3: vertex has a malformed number 'abc'" render "$tmp/abc.obj" --size 8x8 \
  -o "$tmp/out.png"
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nbevel off\nxyzzy 1\nf 1 2 3\n' >"$tmp/odd.obj"
"$rowtrace" render "$tmp/odd.obj" --size 8x8 -q -o "$tmp/odd.png" 2>"$tmp/stderr" ||
  { echo "FAIL an OBJ with an unknown statement was refused"; cat "$tmp/stderr"; fail=1; }
grep -q "^warning: $tmp/odd.obj:5: unknown statement 'xyzzy'; skipped" "$tmp/stderr" ||
  { echo "FAIL no warning at the unknown statement:"; cat "$tmp/stderr"; fail=1; }

# A pipe or a device as the scene (or through a link) is refused, not waited on or read
# without end; a file name that is not UTF-8 still gets its report.
mkfifo "$tmp/pipe.nff"
ln -s /dev/zero "$tmp/zero.nff"
for scene in pipe zero; do
  timeout 20 "$rowtrace" render "$tmp/$scene.nff" --size 8x8 -o "$tmp/out.png" 2>"$tmp/stderr"
  rc=$?
  [[ $rc == 2 && $(wc -l <"$tmp/stderr") == 1 ]] && grep -q "$scene.nff: not a plain file" "$tmp/stderr" ||
    { echo "FAIL $scene.nff as the scene: exit $rc, $(cat "$tmp/stderr")"; fail=1; }
done
rm -f "$tmp/pipe.nff" "$tmp/zero.nff" "$tmp/out.png"
odd=$(printf '%s/n\xffme.nff' "$tmp")
cp "$2/scenes/spd/balls-2.nff" "$odd"
"$rowtrace" render "$odd" --size 8x8 -q -o "$tmp/odd-name.png" --report "$tmp/odd-name.json" 2>"$tmp/stderr" &&
  python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$tmp/odd-name.json" ||
  { echo "FAIL a scene whose name is not UTF-8, with --report: $(cat "$tmp/stderr")"; fail=1; }
rm -f "$odd"

# A file refused for its last problem says that alone, not the warnings before it.
printf 'b 0 0 0\ns 0 0 0 1\n' >"$tmp/no-view.nff"
expect_usage_error "NFF without a view, after a warning" "no-view.nff: no view ('v') in the file" render \
  "$tmp/no-view.nff" -o "$tmp/out.png"

((fail == 0)) && echo "cli usage: all checks passed"
exit $fail
