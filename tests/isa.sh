#!/usr/bin/env bash
# ROWTRACE_ISA: every ISA this CPU runs gives the same image bytes on the flat path; an
# unknown or missing ISA is one error line and exit 2, with no image; an MPI job whose ranks
# are forced to different ISAs runs the lowest on all of them (Embree's hits depend on it)
# and gives the bytes of one process at that ISA. The kernels built for wide ISAs share no
# symbol but their table with the rest of the binary, which runs anywhere.
set -u
BIN=$1
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
MPIRUN=(mpirun --oversubscribe --bind-to none --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi)
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail=0
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }

mapfile -t ISAS < <(unset ROWTRACE_ISA; "$BIN" info | sed -n 's/^cpu *runs \([^;]*\);.*/\1/p' | tr ',' '\n' | tr -d ' ')
[ "${#ISAS[@]}" -ge 1 ] || { echo "FAIL: rowtrace info names no ISA this CPU runs"; exit 1; }
echo "this CPU runs: ${ISAS[*]}"

# The flat path: whitted's spheres and the pyramid's triangles.
for scene in whitted pyramid; do
  before=$fail
  for isa in "${ISAS[@]}"; do
    ROWTRACE_ISA=$isa "$BIN" render "$scene" --size 120x90 --aa 4 -q 2>/dev/null -o "$WORK/$scene-$isa.pfm" \
      --report "$WORK/$scene-$isa.json" || { echo "FAIL: $scene with $isa: exit $?"; fail=1; continue; }
    got=$(field "$WORK/$scene-$isa.json" isa)/$(field "$WORK/$scene-$isa.json" intersector)
    [ "$got" = "$isa/flat" ] || { echo "FAIL: $scene forced to $isa reports $got"; fail=1; }
    if ! cmp -s "$WORK/$scene-${ISAS[0]}.pfm" "$WORK/$scene-$isa.pfm"; then
      echo "FAIL: $scene: $isa's image differs from ${ISAS[0]}'s"; fail=1
    fi
  done
  [ $fail = "$before" ] && echo "ok: $scene, flat path: the same bytes on ${ISAS[*]}"
done

refused() {  # ROWTRACE_ISA value, what the one line must say
  local out
  out=$(ROWTRACE_ISA=$1 "$BIN" render whitted --size 32x24 -q -o "$WORK/refused.png" 2>&1)
  local rc=$?
  if [ $rc != 2 ] || [ "$(printf '%s\n' "$out" | wc -l)" != 1 ] || [[ $out != *"$2"* ]] ||
    [ -e "$WORK/refused.png" ]; then
    echo "FAIL: ROWTRACE_ISA=$1: exit $rc, said:"; printf '%s\n' "$out" | sed 's/^/  | /'; fail=1
  else
    echo "ok: ROWTRACE_ISA=$1 is refused: $out"
  fi
}
refused avx3 "unknown ISA"
refused AVX2 "unknown ISA"
for isa in sse4.2 avx2 avx512; do
  [[ " ${ISAS[*]} " == *" $isa "* ]] || refused $isa "this CPU lacks it"
done

# glibc picks some libm functions' variant by the CPU (FMA or SSE2), whatever ROWTRACE_ISA
# says, and powf's two round apart in rare last bits. With glibc's FMA variants switched off,
# as on a CPU without FMA, the render path gives the same bytes.
if grep -qw fma /proc/cpuinfo; then
  before=$fail
  for scene in whitted teapot-3 orbit; do
    args=(render "$scene" --size 160x120 --aa 4 -q)
    [ "$scene" = orbit ] && args+=(--frames 61)
    "$BIN" "${args[@]}" -o "$WORK/libm-fma.pfm" || fail=1
    GLIBC_TUNABLES=glibc.cpu.hwcaps=-FMA,-AVX2 "$BIN" "${args[@]}" -o "$WORK/libm-sse2.pfm" || fail=1
    cmp -s "$WORK/libm-fma.pfm" "$WORK/libm-sse2.pfm" ||
      { echo "FAIL: $scene: libm's SSE2 variants give other bytes than its FMA ones"; fail=1; }
  done
  [ $fail = "$before" ] && echo "ok: whitted, teapot-3, orbit: the same bytes with libm's FMA and SSE2 variants"
fi

# Two ranks forced to different ISAs, the higher one on the root: the job pins the lower.
if [ "${#ISAS[@]}" -ge 2 ] && command -v mpirun >/dev/null; then
  low=${ISAS[0]} high=${ISAS[-1]}
  for scene in teapot-3 whitted; do
    args=(render "$scene" --size 96x72 --aa 4 -q)
    ROWTRACE_ISA=$low "$BIN" "${args[@]}" -o "$WORK/single.pfm" || fail=1
    ROWTRACE_ISA=$high "$BIN" "${args[@]}" -o "$WORK/high.pfm" || fail=1
    # On Embree's path the two differ, and only the pin makes the job's image one of them.
    cmp -s "$WORK/single.pfm" "$WORK/high.pfm" || echo "($scene: one process at $high and one at $low differ)"
    timeout 120 "${MPIRUN[@]}" -np 1 -x ROWTRACE_ISA="$high" "$BIN" "${args[@]}" --threads 1 \
      -o "$WORK/mixed.pfm" --report "$WORK/mixed.json" : \
      -np 1 -x ROWTRACE_ISA="$low" "$BIN" "${args[@]}" --threads 1 \
      -o "$WORK/mixed.pfm" --report "$WORK/mixed.json" >"$WORK/log" 2>&1 ||
      { echo "FAIL: $scene, mixed-ISA job: exit $?"; sed 's/^/  | /' "$WORK/log"; fail=1; continue; }
    if [ "$(field "$WORK/mixed.json" isa)" != "$low" ]; then
      echo "FAIL: $scene: ranks at $high and $low ran $(field "$WORK/mixed.json" isa)"; fail=1
    elif ! cmp -s "$WORK/single.pfm" "$WORK/mixed.pfm"; then
      echo "FAIL: $scene: the $high+$low job's image differs from one process at $low"; fail=1
    else
      echo "ok: $scene: ranks at $high and $low run $low, the bytes of one process at $low"
    fi
  done
fi

# Code built for a wide ISA must share no symbol with the rest of the binary: the linker
# could pick such a copy of an inline function for baseline code too, which would then run
# AVX-512 instructions on any CPU. Kernel and packet objects define their table alone; the
# renderer's define only templates instantiated for their own ISA.
lib=$(dirname "$BIN")/CMakeFiles
if command -v nm >/dev/null && [ -e "$lib/rowtrace_accel.dir/src/accel/flat_kernels_avx512.cpp.o" ]; then
  before=$fail
  check_symbols() {  # object, pattern every external symbol must match
    local extra
    # (AddressSanitizer's __odr_asan markers and the exception personality's weak pointer,
    # DW.ref.__gxx_personality_v0, are data, and carry no code.)
    extra=$(nm -C --defined-only --extern-only "$1" | grep -v -E "$2| __odr_asan| DW\.ref\.__gxx_personality_v0$")
    if [ -n "$extra" ]; then
      echo "FAIL: $(basename "$1") defines more than it should:"; printf '%s\n' "$extra" | sed 's/^/  | /'
      fail=1
    fi
  }
  n=0
  for isa in sse42:0 avx2:1 avx512:2; do
    check_symbols "$lib/rowtrace_accel.dir/src/accel/flat_kernels_${isa%:*}.cpp.o" ' rowtrace::kFlatKernels[A-Za-z0-9]*$'
    check_symbols "$lib/rowtrace_accel.dir/src/accel/embree_packets_${isa%:*}.cpp.o" ' rowtrace::kEmbreePackets[A-Za-z0-9]*$'
    check_symbols "$lib/rowtrace_render.dir/src/render/whitted_isa_${isa%:*}.cpp.o" "<\(rowtrace::Isa\)${isa#*:}>"
    n=$((n + 3))
  done
  [ $fail = "$before" ] && echo "ok: the $n objects built per ISA share no symbol with baseline code"
fi
exit $fail
