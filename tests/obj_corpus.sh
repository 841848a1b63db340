#!/usr/bin/env bash
# OBJ files as users have them: every OBJ of Debian's assimp-testmodels (a corpus written
# by others, for assimp's own tests) renders, or is refused with exit 2 and file:line; none
# crashes or takes over 5 s. The expected outcome of each file is below, with the reason
# for each refusal and for each image with nothing in it. Skips (77) when the package is
# not installed: `make test-corpus` installs it and runs this.
set -u
BIN=$1
ROOT=$2
MODELS=/usr/share/assimp/models
command -v dpkg >/dev/null && dpkg -s assimp-testmodels >/dev/null 2>&1 && [[ -d $MODELS/OBJ ]] ||
  { echo "skip: assimp-testmodels not installed (make test-corpus installs it)"; exit 77; }
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

# file | outcome | why. Outcomes: `drawn` (an image with the model in it), `blank` (an image
# of the background only), `refused LINE` (exit 2, an error naming file:LINE, no image).
EXPECTED="
WusonOBJ.obj|drawn|
box.obj|drawn|usemtl without any mtllib: the default material, a warning
box_UTF16BE.obj|drawn|UTF-16 text after a byte order mark
box_longline.obj|drawn|a face of 936 corners (one square, 234 times round)
box_mat_with_spaces.obj|drawn|a material name with spaces
box_without_lineending.obj|drawn|no line break at the end
concave_polygon.obj|drawn|a keyhole ring: ear-clipped, its hole open
cube_mtllib_after_g.obj|drawn|its mtllib names a missing file: the default material, a warning
cube_usemtl.obj|drawn|usemtl of materials its MTL lacks: the default material, a warning
cube_with_vertexcolors.obj|drawn|vertex colours
cube_with_vertexcolors_uni.obj|drawn|vertex colours
empty_mat.obj|drawn|
multiple_spaces.obj|drawn|
number_formats.obj|blank|its one face, (0 0 0) (1 2 3) (-1 -2 -3), has zero area: skipped, a warning
point_cloud.obj|blank|points only: nothing a ray tracer can hit
regr01.obj|drawn|
regr_3429812.obj|drawn|
space_in_material_name.obj|drawn|a material name with spaces
spider.obj|drawn|textured (map_Kd with Windows separators); a zero normal at line 1560
testline.obj|blank|lines only
testmixed.obj|drawn|
testpoints.obj|blank|points only
empty.obj|blank|an empty file
malformed.obj|refused 23|a face names vertex 12 of 8
malformed2.obj|drawn|usemtl of a material no library defines: the default material, a warning
"

# The background of a bare OBJ's image, 8-bit sRGB of linear (0.1, 0.1, 0.12); the pixels
# of another colour, and the colour at (x, y), of a binary PPM.
ppm() {  # file, then "covered" or "x y"
  python3 - "$@" <<'PY'
import sys
data = open(sys.argv[1], "rb").read()
fields, pos = [], 0
while len(fields) < 4:  # P6 width height maxval, whitespace separated
    while data[pos:pos + 1].isspace(): pos += 1
    start = pos
    while not data[pos:pos + 1].isspace(): pos += 1
    fields.append(data[start:pos])
w, h = int(fields[1]), int(fields[2])
px = data[pos + 1:]
enc = lambda v: round(255 * (12.92 * v if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055))
bg = bytes([enc(0.1), enc(0.1), enc(0.12)])
if sys.argv[2] == "covered":
    print(sum(px[i:i + 3] != bg for i in range(0, 3 * w * h, 3)))
else:
    x, y = int(sys.argv[2]), int(sys.argv[3])
    print(*px[3 * (y * w + x):3 * (y * w + x) + 3])
PY
}

fail=0
listed=$(dpkg -L assimp-testmodels | grep -i '\.obj$' | sort)
[[ $(wc -l <<<"$listed") -ge 25 ]] || { echo "FAIL: assimp-testmodels lists fewer than 25 OBJ files"; fail=1; }
for path in $listed; do
  name=$(basename "$path")
  line=$(grep "^$name|" <<<"$EXPECTED")
  [[ -n $line ]] || { echo "FAIL: $name: no expected outcome listed"; fail=1; continue; }
  IFS='|' read -r _ expect why <<<"$line"
  out=$WORK/${name%.*}.ppm
  start=$(date +%s.%N)
  timeout 5 "$BIN" render "$path" --size 320x240 -q -o "$out" 2>"$WORK/err"
  rc=$?
  seconds=$(echo "$(date +%s.%N) - $start" | bc)
  got=
  case $rc in
    0) covered=$(ppm "$out" covered); ((covered > 0)) && got=drawn || got=blank ;;
    2) got="refused $(sed -n "s|^error: $path:\([0-9]*\): .*|\1|p" "$WORK/err" | head -1)"
       [[ -e $out ]] && { echo "FAIL: $name: refused, yet an image was written"; fail=1; } ;;
    124) got="over 5 s" ;;
    *) got="exit $rc" ;;
  esac
  if [[ $got == "$expect" ]]; then
    printf 'ok: %-32s %-12s %5.2f s  %s\n' "$name" "$got" "$seconds" "$why"
  else
    echo "FAIL: $name: expected '$expect' ($why), got '$got'"; sed 's/^/  | /' "$WORK/err" | head -5
    fail=1
  fi
done

# What the outcomes above cannot see.
# The ring's hole: the framing centres the ring, and its centre shows the background.
centre=$(ppm "$WORK/concave_polygon.ppm" 160 120)
ring=$(ppm "$WORK/concave_polygon.ppm" covered)
bg=$(ppm "$WORK/point_cloud.ppm" 160 120)
[[ $centre == "$bg" && $ring -gt 500 ]] ||
  { echo "FAIL: concave_polygon.obj: centre pixel $centre (background $bg), $ring pixels of ring"; fail=1; }
# The vertex-colour cube is coloured: at its middle the channels differ (grey has none).
read -r r g b <<<"$(ppm "$WORK/cube_with_vertexcolors.ppm" 160 120)"
((r - b > 20 || b - r > 20 || r - g > 20 || g - r > 20)) ||
  { echo "FAIL: cube_with_vertexcolors.obj: grey at its centre ($r $g $b)"; fail=1; }
# The textured spider against its image as rendered when textures came in (PSNR: rounding
# differs across CPUs and compilers; without its textures the spider scores 17 dB).
"$BIN" render "$MODELS/OBJ/spider.obj" --size 640x480 -q -o "$WORK/spider.png" 2>/dev/null &&
  "$BIN" compare "$ROOT/tests/data/spider-640x480.png" "$WORK/spider.png" --min-psnr 40 --min-ssim 0.99 \
    >"$WORK/cmp" || { echo "FAIL: spider.obj differs from tests/data/spider-640x480.png:"; cat "$WORK/cmp"; fail=1; }
((fail == 0)) && echo "ok: concave ring open, vertex colours, textured spider as its golden image"
exit $fail
