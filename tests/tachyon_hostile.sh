#!/usr/bin/env bash
# Hostile Tachyon .dat input: truncated files, unknown keywords, counts that overflow,
# VERTEXARRAY indices out of range, INCLUDE loops, missing images, bad numbers. Each must
# end with exit 2, one "error: FILE:LINE..." line naming the right file and line, no image
# file, and within 5 s (a hang or a crash fails). Also under mpirun, where the error must
# come once, from rank 0.
set -u
BIN=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work" || exit 1
fail=0

head='BEGIN_SCENE
RESOLUTION 16 16
CAMERA ZOOM 1 ASPECTRATIO 1 ANTIALIASING 0 RAYDEPTH 4
  CENTER 0 0 -5 VIEWDIR 0 0 1 UPDIR 0 1 0
END_CAMERA
LIGHT CENTER 4 4 -4 RAD 0.1 COLOR 1 1 1
TEXDEF red AMBIENT 0.1 DIFFUSE 0.8 SPECULAR 0 OPACITY 1 COLOR 1 0 0 TEXFUNC 0'
# header lines: 7; the statement under test is on line 8.

# check NAME FILE LINE [AT] [LAUNCHER...]: rendering FILE fails at LINE of AT (FILE).
check() {
  local name=$1 file=$2 line=$3 at=$2
  shift 3
  [[ $# -gt 0 && $1 == *.dat ]] && { at=$1; shift; }
  rm -f out.png
  local start end rc
  start=$(date +%s%N)
  timeout 5 "$@" "$BIN" render "$file" -q -o out.png >stdout 2>stderr
  rc=$?
  end=$(date +%s%N)
  local errors
  errors=$(grep -c '^error: ' stderr)
  if [[ $rc != 2 ]]; then
    echo "FAIL $name: exit $rc, not 2 ($(head -c 300 stderr))"; fail=1
  elif [[ $errors != 1 ]]; then
    echo "FAIL $name: $errors error lines, not 1:"; sed 's/^/  | /' stderr; fail=1
  elif ! grep -q "^error: [^ ]*$(basename "$at"):$line[:]" stderr; then
    echo "FAIL $name: the error does not name $(basename "$at"):$line: $(cat stderr)"; fail=1
  elif [[ -e out.png ]]; then
    echo "FAIL $name: an image was written"; fail=1
  else
    echo "ok   $name ($(( (end - start) / 1000000 )) ms): $(grep '^error: ' stderr)"
  fi
}

scene() { printf '%s\n%s\n' "$head" "$2" >"$1"; }

scene unknown.dat 'SPHERE CENTER 0 0 0 RAD 1 red
TORUS CENTER 0 0 0 RAD 1 red'
check "unknown keyword" unknown.dat 9
scene number.dat 'SPHERE CENTER 0 0 0 RAD 1.0.0 red'
check "malformed number" number.dat 8
scene nan.dat 'SPHERE CENTER 0 nan 0 RAD 1 red'
check "a coordinate that is not finite" nan.dat 8
scene huge.dat 'SPHERE CENTER 0 0 0 RAD 1e999 red'
check "a number past float's range" huge.dat 8
scene overflow.dat 'VERTEXARRAY NUMVERTS 99999999999999999999'
check "NUMVERTS that overflows" overflow.dat 8
scene toomany.dat 'VERTEXARRAY NUMVERTS 2147483647'
check "NUMVERTS past any file" toomany.dat 8
scene trimesh.dat 'VERTEXARRAY NUMVERTS 3
COORDS 0 0 0 1 0 0 0 1 0
NORMALS 0 0 -1 0 0 -1 0 0 -1
TEXTURE AMBIENT 0.1 DIFFUSE 0.8 SPECULAR 0 OPACITY 1 COLOR 1 1 1 TEXFUNC 0
TRIMESH 4294967297
0 1 2
END_VERTEXARRAY'
check "TRIMESH count that overflows" trimesh.dat 12
scene index.dat 'VERTEXARRAY NUMVERTS 3
COORDS 0 0 0 1 0 0 0 1 0
NORMALS 0 0 -1 0 0 -1 0 0 -1
TEXTURE AMBIENT 0.1 DIFFUSE 0.8 SPECULAR 0 OPACITY 1 COLOR 1 1 1 TEXFUNC 0
TRIMESH 1
0 1 3
END_VERTEXARRAY'
check "VERTEXARRAY index out of range" index.dat 13
scene strip.dat 'VERTEXARRAY NUMVERTS 3
COORDS 0 0 0 1 0 0 0 1 0
NORMALS 0 0 -1 0 0 -1 0 0 -1
TEXTURE AMBIENT 0.1 DIFFUSE 0.8 SPECULAR 0 OPACITY 1 COLOR 1 1 1 TEXFUNC 0
TRISTRIP 4 0 1 2 -1
END_VERTEXARRAY'
check "TRISTRIP index below 0" strip.dat 12
scene image.dat 'SPHERE CENTER 0 0 0 RAD 1 TEXTURE AMBIENT 0.1 DIFFUSE 0.8 SPECULAR 0 OPACITY 1
  COLOR 1 1 1 TEXFUNC 8 no-such-image.ppm CENTER 0 0 0 ROTATE 0 0 0 SCALE 1 1 1'
check "missing image" image.dat 9
scene volume.dat 'SCALARVOL MIN 0 0 0 MAX 1 1 1 DIM 2 2 2 FILE vol.raw red'
check "SCALARVOL" volume.dat 8
scene texname.dat 'SPHERE CENTER 0 0 0 RAD 1 blue'
check "texture never defined" texname.dat 8

# INCLUDE loops: directly, and through a second file; the error is at the INCLUDE that
# closes the loop.
scene self.dat 'INCLUDE self.dat'
check "INCLUDE of itself" self.dat 8
printf 'SPHERE CENTER 0 0 0 RAD 1 red\nINCLUDE loop-a.dat\n' >loop-b.dat
scene loop-a.dat 'INCLUDE loop-b.dat'
check "INCLUDE loop through another file" loop-a.dat 2 loop-b.dat
scene noinclude.dat 'INCLUDE not-there.dat'
check "INCLUDE of a missing file" noinclude.dat 8

# A whole scene cut off at every few bytes: each cut is a plain error or, where the cut
# falls after the last statement, a render; never a crash, a hang or an image on failure.
scene whole.dat 'SPHERE CENTER 0 0 0 RAD 1 red
FCYLINDER BASE 0 0 0 APEX 0 2 0 RAD 0.2 red
RING CENTER 0 0 1 NORMAL 0 0 1 INNER 0.5 OUTER 1 red
END_SCENE'
size=$(stat -c %s whole.dat)
cuts=0 bad=0
for ((n = 1; n < size; n += 7)); do
  head -c "$n" whole.dat >cut.dat
  rm -f out.png
  timeout 5 "$BIN" render cut.dat -q -o out.png >/dev/null 2>stderr
  rc=$?
  cuts=$((cuts + 1))
  if [[ $rc == 2 ]]; then
    grep -q '^error: [^ ]*cut.dat:[0-9]*[:]' stderr && [[ ! -e out.png ]] ||
      { echo "FAIL cut at $n bytes: $(cat stderr)"; bad=$((bad + 1)); }
  elif [[ $rc == 0 ]]; then
    [[ -s out.png ]] || { echo "FAIL cut at $n bytes: exit 0 without an image"; bad=$((bad + 1)); }
  else
    echo "FAIL cut at $n bytes: exit $rc: $(head -c 300 stderr)"; bad=$((bad + 1))
  fi
done
((bad)) && fail=1
echo "ok   $cuts truncations of whole.dat: $bad failed"

# Under MPI the error comes once, from rank 0, and no rank hangs.
if command -v mpirun >/dev/null; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  check "VERTEXARRAY index out of range, 2 ranks" index.dat 13 \
    mpirun --oversubscribe --mca pml ob1 --mca btl vader,self,tcp -np 2
fi

((fail)) && exit 1
echo "tachyon hostile input: all checks passed"
