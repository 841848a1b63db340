#!/usr/bin/env bash
# The layers of src/ are the libraries CMakeLists.txt declares; no #include may run up
# their order or reach a library that its layer does not link (tests/lib/layers.py). The
# check must pass on the tree, and fail on each stray include planted in a copy of it.
set -u
SRC=$2
CHECK=(python3 "$SRC/tests/lib/layers.py")
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail=0

if ! "${CHECK[@]}" "$SRC/src" "$SRC/CMakeLists.txt" >"$WORK/out"; then
  echo "FAIL: includes that break the layers:"; sed 's/^/  | /' "$WORK/out"; fail=1
else
  echo "ok: every include of src/ keeps to its layer"
fi

plant() {  # file under src/, the line to add, what the error must say
  local file=$1 line=$2 expect=$3
  rm -rf "$WORK/src" && cp -r "$SRC/src" "$WORK/src"
  printf '%s\n' "$line" >>"$WORK/src/$file"
  local n
  n=$(wc -l <"$WORK/src/$file")
  if "${CHECK[@]}" "$WORK/src" "$SRC/CMakeLists.txt" >"$WORK/out"; then
    echo "FAIL: planted '$line' in $file, and the check passed"; fail=1
  elif ! grep -q "^src/$file:$n: .*$expect" "$WORK/out"; then
    echo "FAIL: planted '$line' in $file:$n; the check said:"; sed 's/^/  | /' "$WORK/out"; fail=1
  else
    echo "ok: planted '$line' in $file is refused"
  fi
}
plant render/camera.h '#include <embree3/rtcore.h>' 'belongs to embree'
plant scene/scene.cpp '#include <mpi.h>' 'belongs to MPI'
plant interp/interpolator.cpp '#include <tbb/parallel_for.h>' 'belongs to TBB'
plant cli/info.cpp '#include <png.h>' 'belongs to PNG'
plant render/renderer.cpp '#include "cluster/frame.h"' 'does not link cluster/'
plant image/metrics.cpp '#include "scene/scene.h"' 'does not link scene/'
plant core/vec.h '#include "render/camera.h"' 'does not link render/'
exit $fail
