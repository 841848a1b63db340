#!/usr/bin/env bash
# Tachyon's own example scenes (Debian's tachyon-doc) against Tachyon itself (Debian's
# tachyon-bin-nox): each scene renders in both at its own resolution with antialiasing off,
# and rowtrace's image must match Tachyon's, or the scene has the outcome listed below.
# Coverage (which pixels show an object) is compared on a copy of each scene shaded
# SHADER_MODE LOWEST, where both renderers paint every hit white on black. Skips (77) when
# either package is missing: `make test-tachyon` installs both and runs this.
#
# Environment: TACHYON_EXAMPLES_REPORT=FILE writes the per-scene table (markdown) there;
# TACHYON_EXAMPLES_ONLY="a b" checks those scenes only.
set -u
BIN=$1
ROOT=$2
SCENES=/usr/share/doc/tachyon/examples/scenes
TACHYON=$(command -v tachyon-nox || command -v tachyon || true)
[[ -n $TACHYON && -d $SCENES ]] ||
  { echo "skip: tachyon-bin-nox or tachyon-doc not installed (make test-tachyon installs them)"; exit 77; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# scene | outcome | why. Outcomes:
#   match         both render; PSNR >= 30 dB, coverage agrees on >= 99.5 % of pixels
#   refused LINE  Tachyon renders it, rowtrace exits 2 naming file:LINE and writes nothing
#   both-refuse LINE  Tachyon writes no image either
EXPECTED="
2balls.dat|match|
820spheres.dat|match|
attenuation.dat|match|
balls.dat|match|
clipplanes.dat|match|
dna.dat|match|
dnadof.dat|match|depth of field: antialiasing off gives both the pinhole's image
engine.dat|refused 19|SCALARVOL: volume rendering is not built
fisheye.dat|match|
fog.dat|match|
gridtest.dat|match|
imagedef.dat|refused 88|it names an image that is not there on purpose (::nosuchpicturecrashtest): Tachyon warns and paints it grey
island.dat|match|SCAPE: Tachyon's random landscape, grown from its own generator and seed
janbadoutput.dat|match|
lame.dat|match|
lattice.dat|match|
lavablobs.dat|match|
lscapes.dat|match|SCAPE, as island.dat
model2.dat|match|
model3.dat|match|
model4.dat|match|
model6.dat|match|
msti.dat|refused 17|its image imaps/msti_logo.ppm is not shipped: Tachyon warns and paints it grey
null.dat|match|
null2.dat|match|
polycyl.dat|match|
room.dat|match|
sc98.dat|match|
sc98ao.dat|match|
skull.dat|refused 19|SCALARVOL: volume rendering is not built
smallballs.dat|match|
space.dat|match|
spotlight.dat|match|
teapot.dat|match|
tetra.dat|match|
texfree.dat|match|
texture.dat|both-refuse 37|TEXFUNC 7 with no image file: both read the next word, PLANE, as its name
tpolytest.dat|match|
transtest.dat|match|
trypsin4pti.dat|match|
umr.dat|match|
umrfrustum.dat|match|
voltest.dat|refused 19|SCALARVOL: volume rendering is not built
"

# "psnr pixels_over_8 pixels" of B against A.
compare() {
  "$BIN" compare --json "$1" "$2" 2>/dev/null |
    sed -n 's/^ *"\(psnr\|pixels_over_8\|pixels\|identical\)": \([^,]*\),*$/\1=\2/p' | tr '\n' ' '
}

cp -r "$SCENES" "$WORK/scenes"
cd "$WORK/scenes" || exit 1
fail=0
report="| scene | outcome | PSNR (dB) | coverage agrees | rowtrace (s) | Tachyon (s) |
| --- | --- | --- | --- | --- | --- |"
psnrs=()
while IFS='|' read -r scene outcome why; do
  [[ -z $scene ]] && continue
  name=${scene%.dat}
  if [[ -n ${TACHYON_EXAMPLES_ONLY:-} && " $TACHYON_EXAMPLES_ONLY " != *" $name "* ]]; then continue; fi
  ours=$WORK/$name.png theirs=$WORK/$name.ppm
  t0=$(date +%s.%N)
  "$TACHYON" "$scene" -aasamples 0 -numthreads 2 -format PPM -o "$theirs" >"$WORK/$name.tachyon.log" 2>&1
  t1=$(date +%s.%N)
  timeout 60 "$BIN" render "$scene" --aa 1 --threads 2 -o "$ours" >"$WORK/$name.log" 2>&1
  rc=$?
  t2=$(date +%s.%N)
  times=$(awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN { printf "%.2f | %.2f", c - b, b - a }')
  case $outcome in
    match)
      if ((rc != 0)) || [[ ! -s $ours ]]; then
        echo "FAIL $scene: rowtrace exited $rc: $(tail -1 "$WORK/$name.log")"; fail=1; continue
      fi
      [[ -s $theirs ]] || { echo "FAIL $scene: Tachyon wrote no image"; fail=1; continue; }
      # The LOWEST copy: the last SHADER_MODE wins, so it goes just before END_SCENE.
      lowest=${name}_lowest.dat
      sed 's/^\([[:space:]]*\)[Ee][Nn][Dd]_[Ss][Cc][Ee][Nn][Ee]/SHADER_MODE LOWEST END_SHADER_MODE\n&/' \
        "$scene" >"$lowest"
      grep -q "^SHADER_MODE LOWEST" "$lowest" || { echo "FAIL $scene: no END_SCENE line"; fail=1; continue; }
      "$TACHYON" "$lowest" -aasamples 0 -numthreads 2 -format PPM -o "$WORK/${name}_lowest.ppm" >/dev/null 2>&1
      "$BIN" render "$lowest" --aa 1 -o "$WORK/${name}_lowest.png" >/dev/null 2>&1 ||
        { echo "FAIL $scene: its LOWEST copy does not render"; fail=1; continue; }
      eval "$(compare "$WORK/${name}_lowest.ppm" "$WORK/${name}_lowest.png")"
      agree=$(awk -v n="$pixels" -v d="$pixels_over_8" 'BEGIN { printf "%.3f", 100 * (n - d) / n }')
      if awk -v a="$agree" 'BEGIN { exit !(a < 99.5) }'; then
        echo "FAIL $scene: coverage agrees on $agree % of pixels (want >= 99.5 %)"; fail=1
      fi
      eval "$(compare "$theirs" "$ours")"
      [[ $psnr == null ]] && psnr=inf  # identical images
      shown=$psnr
      [[ $psnr != inf ]] && shown=$(printf '%.1f' "$psnr")
      psnrs+=("$psnr")
      if [[ $psnr != inf ]] && awk -v p="$psnr" 'BEGIN { exit !(p < 30) }'; then
        echo "FAIL $scene: PSNR $shown dB against Tachyon's image (want >= 30)"; fail=1
      fi
      report+=$'\n'"| $name | $outcome | $shown | $agree % | $times |"
      echo "ok   $scene: $outcome, PSNR $shown dB, coverage $agree %"
      ;;
    refused* | both-refuse*)
      line=${outcome#* }
      msg=$(tail -1 "$WORK/$name.log")
      if ((rc != 2)) || [[ $msg != *"$scene:$line:"* ]] || [[ -e $ours ]]; then
        echo "FAIL $scene: want exit 2, an error at $scene:$line and no image; got exit $rc: $msg"; fail=1
        continue
      fi
      if [[ $outcome == both-refuse* && -s $theirs ]]; then
        echo "FAIL $scene: Tachyon renders it now; the expected outcome is out of date"; fail=1
      fi
      if [[ $outcome == refused* && ! -s $theirs ]]; then
        echo "FAIL $scene: Tachyon wrote no image; the expected outcome is out of date"; fail=1
      fi
      report+=$'\n'"| $name | ${outcome%% *}: ${why} | | | $times |"
      echo "ok   $scene: $outcome ($msg)"
      ;;
  esac
done <<<"$EXPECTED"

# Every example scene is listed, so that a new one cannot pass unnoticed.
for f in "$SCENES"/*.dat; do
  grep -q "^$(basename "$f")|" <<<"$EXPECTED" || { echo "FAIL $(basename "$f"): not listed"; fail=1; }
done

# Our own scenes written as VMD's TachyonDisplayDevice and as Tachyon users write them
# (tests/data/tachyon/vmd-export.dat: Perspective_DoF FocalDist, AO, Background_Gradient,
# Fog Exp2, a clip group, capped FCylinders, a coloured VertexArray with TriMesh and
# TriStrip, STri, VCSTri; scenes/examples/molecule.dat), against Tachyon. Tachyon 0.99b6
# knows FocalDist as FocalLength (VMD writes the newer name); with antialiasing off both
# give the pinhole's image.
if [[ -z ${TACHYON_EXAMPLES_ONLY:-} ]]; then
  for own in "$ROOT/tests/data/tachyon/vmd-export.dat" "$ROOT/scenes/examples/molecule.dat"; do
    name=$(basename "$own" .dat)
    sed 's/FocalDist/FocalLength/' "$own" >"$WORK/$name.dat"
    "$TACHYON" "$WORK/$name.dat" -aasamples 0 -numthreads 2 -format PPM -o "$WORK/$name.ppm" >/dev/null 2>&1
    if ! "$BIN" render "$own" --aa 1 -q -o "$WORK/$name.png" 2>"$WORK/$name.log" || [[ ! -s $WORK/$name.ppm ]]; then
      echo "FAIL $name.dat: did not render in both: $(tail -1 "$WORK/$name.log")"; fail=1; continue
    fi
    eval "$(compare "$WORK/$name.ppm" "$WORK/$name.png")"
    [[ $psnr == null ]] && psnr=1000
    if awk -v p="$psnr" 'BEGIN { exit !(p < 40) }'; then
      echo "FAIL $name.dat: PSNR $psnr dB against Tachyon's image (want >= 40)"; fail=1
    else
      echo "ok   $name.dat: PSNR $(printf '%.1f' "$psnr") dB"
    fi
  done
fi

if ((${#psnrs[@]} > 0)); then
  median=$(printf '%s\n' "${psnrs[@]}" | sed 's/^inf$/1000/' | sort -g |
    awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }')
  echo "median PSNR of ${#psnrs[@]} matched scenes: $median dB (1000: identical)"
  if [[ -z ${TACHYON_EXAMPLES_ONLY:-} ]] && awk -v m="$median" 'BEGIN { exit !(m < 35) }'; then
    echo "FAIL median PSNR $median dB (want >= 35)"; fail=1
  fi
  report+=$'\n\n'"Median PSNR of the ${#psnrs[@]} matched scenes: $median dB."
fi
[[ -n ${TACHYON_EXAMPLES_REPORT:-} ]] && printf '%s\n' "$report" >"$TACHYON_EXAMPLES_REPORT"
exit $fail
