#!/usr/bin/env bash
# Every shipped scene in every mode must keep its exact image: refactoring may not change a
# single bit. Each render's float image (PFM) is hashed and compared with
# tests/data/image-hashes.txt; MPI runs on 3 ranks under each schedule must give the same
# hash as one process. Floats depend on the CPU's vector width and on the compiler, so the
# list holds one section per machine ("# machine: ..." and its hashes) and the test skips
# on a machine it has no section for.
#   tests/image_hashes.sh BIN SRC [--update]   (--update rewrites this machine's section and
#   keeps the others; say why in the commit, and where images change, update every machine's)
set -u
BIN=$1
SRC=$2
UPDATE=${3:-}
LIST=$SRC/tests/data/image-hashes.txt
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
MPIRUN=(mpirun --oversubscribe --bind-to none --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

machine="$("$BIN" info | awk '$1 == "compiler" || $1 == "build" || $1 == "isa" { $1 = ""; printf "%s;", $0 }')"
MODES=("--step 1" "--step 3" "--step 3 --similar color" "--step 4 --interp block")
SCHEDULES=(paper interleaved dynamic)
mapfile -t SCENES < <("$BIN" scenes | awk '{ print $1 }')
[ "${#SCENES[@]}" -ge 8 ] || { echo "FAIL: rowtrace scenes lists ${#SCENES[@]} scenes"; exit 1; }

render_hash() {  # label, then rowtrace render arguments; prints "label hash"
  local label=$1
  shift
  # --frames 1: an animated scene's first frame; a still scene's only one.
  "$@" --size 96x72 --aa 4 --frames 1 -q -o "$WORK/out.pfm" >"$WORK/log" 2>&1 || {
    echo "FAIL: $label: exit $?"; sed 's/^/  | /' "$WORK/log" | tail -5 >&2; return 1; }
  echo "$label $(sha256sum <"$WORK/out.pfm" | cut -c1-16)"
}

fail=0
: >"$WORK/now"
for scene in "${SCENES[@]}"; do
  for m in "${!MODES[@]}"; do
    # shellcheck disable=SC2086
    render_hash "$scene|${MODES[$m]// /_}" "$BIN" render "$scene" ${MODES[$m]} >>"$WORK/now" || fail=1
  done
done

# This machine's section of the list: the lines after its "# machine:" line, up to the next.
section() {
  awk -v m="# machine: $machine" '/^# machine: / { mine = ($0 == m); next } mine' "$LIST"
}

if [ "$UPDATE" = --update ]; then
  {
    [ -f "$LIST" ] && awk -v m="# machine: $machine" '/^# machine: / { other = ($0 != m) } other' "$LIST"
    echo "# machine: $machine"
    cat "$WORK/now"
  } >"$WORK/list"
  mv "$WORK/list" "$LIST"
  echo "wrote this machine's $(wc -l <"$WORK/now") images to $LIST ($(grep -c '^# machine: ' "$LIST") machines)"
  exit $fail
fi

if ! grep -qxF "# machine: $machine" "$LIST"; then
  echo "skip: no hashes for '$machine'; the list has:"
  sed -n 's/^# machine: /  /p' "$LIST"
  exit 77
fi
section >"$WORK/recorded"
if ! diff "$WORK/recorded" "$WORK/now" >"$WORK/diff"; then
  echo "FAIL: images differ from tests/data/image-hashes.txt (< recorded, > now):"
  sed 's/^/  | /' "$WORK/diff"
  fail=1
fi

# Three ranks under each schedule, each in one of the modes, every scene: the same bytes.
if command -v mpirun >/dev/null; then
  for scene in "${SCENES[@]}"; do
    for s in "${!SCHEDULES[@]}"; do
      m=$(((s + 1) % ${#MODES[@]}))
      label="$scene|${MODES[$m]// /_}"
      # shellcheck disable=SC2086
      got=$(render_hash "$label" timeout 120 "${MPIRUN[@]}" -np 3 "$BIN" render "$scene" ${MODES[$m]} \
        --schedule "${SCHEDULES[$s]}" --threads 1) || { fail=1; continue; }
      if ! grep -qxF "$got" "$WORK/recorded"; then
        echo "FAIL: $label on 3 ranks, ${SCHEDULES[$s]} schedule: $got"
        fail=1
      fi
    done
  done
fi
[ $fail = 0 ] && echo "ok: $(wc -l <"$WORK/now") images match, and their MPI renders"
exit $fail
