#!/bin/bash
# gf-view's shading (formats/scene.md, "Environment", "Materials",
# "Rendering"): each feature in a small scene, the GL image against the exact
# reference (--compare, both renderers shade alike), thresholds at 256x256
# or 128x128 a few dB under what was measured (in brackets; release build,
# llvmpipe, 65x65 geometry images, n = 12 fields):
#   the procedural sky and a lat-long EXR map (background and reflections),
#   a tinted metal with Schlick's Fresnel and Blinn-Phong highlights,
#   a checkered and an image-textured floor, shadows, supersampling;
# a pixel-exact check of the tint (a gold mirror before a white background
# reflects gold at normal incidence, white at grazing); bad images (missing,
# truncated, absurdly large, of the wrong kind, not EXR): one line naming
# the scene line and the file, exit 1, nothing written.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_shading
need_tools gf-view gf-param gf-gimage gf-field gf-pack
V="$GF_BIN/gf-view"
M="$GF_SRC/examples/meshes"
D="$GF_TEST_DATA"
rm -rf obj out
mkdir -p obj out

# ---- Objects and images --------------------------------------------------------
build() { # name mesh gimage-size
  "$GF_BIN/gf-param" -q "$2" -o "obj/$1.uv.obj" &&
    "$GF_BIN/gf-gimage" -q --size "$3" "obj/$1.uv.obj" -o "obj/$1.exr" &&
    "$GF_BIN/gf-field" -q --n 12 "obj/$1.exr" -o "obj/$1.field.exr" &&
    "$GF_BIN/gf-pack" -q "obj/$1.exr" "obj/$1.field.exr" -o "obj/$1.gfp"
}
build ball "$M/ball.obj" 65 && build floor "$M/floor.obj" 17 && build spot "$D/closed-spot.obj" 65 &&
  ok || bad "building the objects"
X="python3 $GF_SRC/tests/make_exr.py"
$X studio obj/studio.exr 128 64 && $X tiles obj/tiles.exr 32 32 && $X gimage obj/gimage.exr 8 8 &&
  $X huge obj/huge.exr && ok || bad "making the EXR images"
head -c 2500 obj/studio.exr >obj/truncated.exr
printf '\211PNG\r\n\032\n' >obj/picture.exr

# A scene: a ball of material $1 on a floor of material $2 with a spot
# behind, in environment $3 (a statement), lit by a key light ($4: its extra
# clauses) and a fill light.
scene() {
  cat <<EOF
gf-scene 1.1
assets obj
camera eye 0 0.7 3.4 target 0 0 0 fov 40
depth 1
$3
ambient 0.12 0.12 0.14
light direction 0.5 1 0.4 color 0.9 0.88 0.82 $4
light direction -0.6 0.5 0.5 color 0.25 0.26 0.3
material chrome diffuse 0.9 0.9 0.9 mirror 0.9 metal 0.8 0.8 0.82 specular 0.8 shininess 120
material gold diffuse 0.9 0.7 0.3 mirror 0.9 metal 1 0.72 0.3 specular 1 shininess 200
material coral diffuse 0.85 0.35 0.28 specular 0.3 shininess 30
material grey diffuse 0.6 0.6 0.6
material checker diffuse 0.85 0.85 0.82 checker 0.2 0.2 0.22 tile 0.25
material tiles image obj/tiles.exr tile 0.5
object ball gfp ball.gfp mesh $M/ball.obj
object floor gfp floor.gfp mesh $M/floor.obj
object spot gfp spot.gfp mesh $D/closed-spot.obj
instance floor material $2 scale 4 translate 0 -0.75 0
instance ball material $1 scale 0.75 translate -0.2 0 0
instance spot material coral scale 0.5 rotate 0 1 0 200 translate 0.9 -0.4 -0.9
EOF
}
SKY='environment sky'
MAP='environment map obj/studio.exr rotate 40'

# shade LABEL SIZE PSNR REFLECTION-PSNR [options]: --compare, failing (exit 1)
# below the thresholds; the measured line goes to out/LABEL.txt.
shade() {
  local label=$1 size=$2 p=$3 r=$4
  shift 4
  if "$V" "$label.scene" --size "$size" --compare --min-psnr "$p" --min-reflection-psnr "$r" \
    --snapshot "out/$label.png" --save-reference "out/$label-ref.png" "$@" >"out/$label.txt" \
    2>"out/$label.err"; then
    ok
  else
    bad "$label: $(cat "out/$label.txt" "out/$label.err" | grep -v '^gf-view: GL\|reference:' | head -3)"
  fi
  echo "cmd_shading: $label $size: $(grep psnr "out/$label.txt" || true)"
}

# ---- Each feature against the exact reference -------------------------------------
# The procedural sky; tinted gold with Fresnel and highlights; the checker.
scene gold checker "$SKY" "" >sky.scene
shade sky 256x256 36 36 # [38.56, 38.99]
# A lat-long EXR map, chrome, the image texture.
scene chrome tiles "$MAP" "" >map.scene
shade map 256x256 36 36 # [38.60, 38.98]
# Shadows from the key light, traced through the fields.
scene chrome checker "$SKY" shadow >shadow.scene
shade shadow 256x256 35 35 # [37.36, 38.94]
# Shadows change the picture (the floor under the ball and the spot).
"$V" shadow.scene --size 64x64 -q --reference --snapshot out/shadow-ref-64.png
"$V" sky.scene --size 64x64 -q --reference --snapshot out/noshadow-ref-64.png
! cmp -s out/shadow-ref-64.png out/noshadow-ref-64.png && ok || bad "shadow makes no difference"
# Supersampling: 4 samples a pixel lifts the agreement (128x128: 1 sample
# [34.88, 35.71] -> 4 samples [40.05, 41.37]), and the scene's own samples
# statement does the same as --samples.
cp shadow.scene aa1.scene
cp shadow.scene aa4.scene
shade aa1 128x128 33 33 --samples 1
shade aa4 128x128 38 38 --samples 4 # [40.05, 41.37]
sed 's/^depth 1$/depth 1\nsamples 4/' shadow.scene >aa4s.scene
"$V" aa4s.scene --size 128x128 -q --snapshot out/aa4s.png
cmp -s out/aa4.png out/aa4s.png && ok || bad "samples 4 in the scene differs from --samples 4"
! cmp -s out/aa4.png out/aa1.png && ok || bad "--samples 4 makes no difference"

# ---- The tint, pixel-exact -----------------------------------------------------------
# A gold mirror (metal 1 0.5 0.2, mirror 1) alone before a white background,
# no light: the centre pixel looks at it head-on and sees F0 = (1, 0.5, 0.2),
# sRGB (255, 188, 124); a rim pixel sees almost white (Schlick's Fresnel).
cat >tint.scene <<EOF
gf-scene 1.1
assets obj
camera eye 0 0 4 target 0 0 0 fov 30
background 1 1 1
ambient 0 0 0
material gold diffuse 0 0 0 mirror 1 metal 1 0.5 0.2
object ball gfp ball.gfp mesh $M/ball.obj
instance ball material gold
EOF
for r in "" --reference; do
  "$V" tint.scene --size 33x33 -q $r --snapshot "out/tint$r.png" || bad "tint $r"
done
cat >pixel.py <<'PY'
# pixel.py PNG X Y: prints pixel (X, Y) of an 8-bit RGB PNG as "R G B".
import sys
from png_rgb import read_rgb
w, h, px = read_rgb(sys.argv[1])
x, y = int(sys.argv[2]), int(sys.argv[3])
print(*px[3 * (y * w + x):3 * (y * w + x) + 3])
PY
for r in "" --reference; do
  c=$(PYTHONPATH="$GF_SRC/tests/support" python3 pixel.py "out/tint$r.png" 16 16)
  # Within one level of (255, 188, 124) (the GL's single precision).
  python3 -c "import sys; a=list(map(int,'$c'.split())); sys.exit(max(abs(x-y) for x,y in zip(a,(255,188,124))) > 1)" &&
    ok || bad "tint$r: the centre pixel is $c, not 255 188 124"
  # Near the rim (pixel 16 of row 1, grazing): Fresnel whitens the blue
  # (measured 152 and 153; 134 a row further in, 124 at the centre).
  e=$(PYTHONPATH="$GF_SRC/tests/support" python3 pixel.py "out/tint$r.png" 16 1)
  python3 -c "import sys; sys.exit(not int('$e'.split()[2]) > 145)" && ok ||
    bad "tint$r: the rim pixel $e is not whiter than the centre"
done

# ---- Bad images: one line naming the scene line and the file, exit 1 -------------------
badimage() { # label, the statement, the message
  scene gold grey "$2" "" >"$1.scene"
  rm -f "out/$1.png"
  local rc=0
  "$V" "$1.scene" --size 16x16 --snapshot "out/$1.png" >/dev/null 2>err.txt || rc=$?
  if [ $rc = 1 ] && grep -q -- "^gf-view: $1.scene:5: obj/$3" err.txt && [ "$(wc -l <err.txt)" = 1 ] &&
    [ ! -e "out/$1.png" ]; then ok; else bad "$1: rc=$rc: $(cat err.txt)"; fi
}
badimage missing 'environment map obj/nothing.exr' "nothing.exr: No such file"
badimage truncated 'environment map obj/truncated.exr' "truncated.exr: corrupt or truncated"
badimage huge 'environment map obj/huge.exr' "huge.exr: bad OpenEXR header.*too large"
badimage gimage 'environment map obj/gimage.exr' "gimage.exr: not an RGB image.*geometry image"
badimage picture 'environment map obj/picture.exr' "picture.exr: not an OpenEXR file"
# A texture: the same checks, on its material's line (14).
scene gold grey "$SKY" "" | sed 's|^material tiles image obj/tiles.exr|material tiles image obj/truncated.exr|' >tex.scene
rc=0
"$V" tex.scene --size 16x16 --snapshot out/tex.png >/dev/null 2>err.txt || rc=$?
[ $rc = 1 ] && grep -q "^gf-view: tex.scene:14: obj/truncated.exr: corrupt or truncated" err.txt &&
  [ ! -e out/tex.png ] && ok || bad "bad texture: rc=$rc: $(cat err.txt)"
# Bad statements and options.
printf 'gf-scene 1.1\ncamera eye 0 0 4 target 0 0 0\nsamples 3\n' >s3.scene
expect_msg 1 "s3.scene:3: samples: a square number" "$V" s3.scene --snapshot out/x.png
printf 'gf-scene 1.1\ncamera eye 0 0 4 target 0 0 0\nmaterial m checker 0 0 0 image a.exr\n' >ci.scene
expect_msg 1 "ci.scene:3: material: give one of 'checker' and 'image'" "$V" ci.scene --snapshot out/x.png
printf 'gf-scene 1.1\ncamera eye 0 0 4 target 0 0 0\nbackground 0 0 0\nenvironment sky\n' >two.scene
expect_msg 1 "two.scene:4: a second background or environment statement" "$V" two.scene --snapshot out/x.png
expect_msg 2 "samples: 3 is not a square" "$V" sky.scene --samples 3 --snapshot out/x.png
absent out/x.png

cmd_end
