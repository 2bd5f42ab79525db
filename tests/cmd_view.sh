#!/bin/bash
# gf-view: usage and bad input; then small objects built through the whole
# pipeline (gf-param, gf-gimage, gf-field, gf-pack) and scenes rendered
# headless (EGL, llvmpipe without a GPU), each GL image compared with the
# exact reference renderer of the same scene and camera:
#  - against the geometry images' own meshes (--reference-gimage), which
#    isolates the field lookup: the first surface must agree (rasterization is
#    exact), and the reflection pixels must reach the PSNR stated per test;
#  - against the original meshes (--reference), which adds the geometry
#    image's approximation of the surface.
# Thresholds hold at 128x128 with 65x65 geometry images and n = 12 fields,
# the sizes this test builds (measured values are in the comments).
set -eu
mkdir -p "$GF_SCRATCH"
cd "$GF_SCRATCH"
rm -rf obj out
mkdir -p obj out
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
V="$GF_BIN/gf-view"
M="$GF_SRC/examples/meshes"

# json FILE KEY: a number from gf-view --json output.
json() { python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"; }
# ge A B: A >= B (floats).
ge() { python3 -c 'import sys; sys.exit(0 if float(sys.argv[1]) >= float(sys.argv[2]) else 1)' "$1" "$2"; }

# ---- Usage --------------------------------------------------------------------
set +e
"$V" >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && grep -q "^gf-view: give exactly one scene file" err.txt && ok || bad "no scene: rc=$rc"
"$V" a.scene --reference >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && grep -q "needs --snapshot" err.txt && ok || bad "--reference alone: rc=$rc"
"$V" a.scene --save-diff d.png >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && grep -q "need --compare" err.txt && ok || bad "--save-diff alone: rc=$rc"
"$V" a.scene --lookup bilinear --snapshot x.png >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && grep -q "lookup" err.txt && ok || bad "bad lookup: rc=$rc"
"$V" a.scene --size 0x10 --snapshot x.png >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && ok || bad "bad size: rc=$rc"
"$V" a.scene --depth 9 --snapshot x.png >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && ok || bad "bad depth: rc=$rc"
set -e

# ---- Bad scenes: exit 1, "gf-view: FILE:LINE: what", no output left ----------
badscene() { # name, expected message pattern, scene text
  printf '%s\n' "$3" >"$1.scene"
  set +e
  "$V" "$1.scene" --snapshot "$1.png" >/dev/null 2>err.txt
  local rc=$?
  set -e
  if [ $rc = 1 ] && grep -q -- "$2" err.txt && [ ! -e "$1.png" ] && [ "$(wc -l <err.txt)" = 1 ]; then
    ok
  else
    bad "bad scene $1: rc=$rc, stderr: $(cat err.txt)"
  fi
}
CAM='camera eye 0 0 4 target 0 0 0'
badscene nohdr "nohdr.scene:1: not a gf scene" "$CAM"
badscene version "version.scene:1: scene version 2 is not supported" "gf-scene 2"
badscene nocam "nocam.scene: no camera statement" $'gf-scene 1\nobject a gfp a.gfp\ninstance a'
badscene noinst "noinst.scene: no instance" $'gf-scene 1\n'"$CAM"
badscene unknown "unknown.scene:3: unknown statement 'sphere'" $'gf-scene 1\n'"$CAM"$'\nsphere 1'
badscene nan "nan.scene:3: 'depth': 'nan' is not a finite number" $'gf-scene 1\n'"$CAM"$'\ndepth nan'
badscene range "range.scene:3: 'mirror' must be in \\[0, 1\\]" $'gf-scene 1\n'"$CAM"$'\nmaterial m mirror 2'
badscene undef "undef.scene:3: instance: no object named 'x'" $'gf-scene 1\n'"$CAM"$'\ninstance x'
badscene twice "twice.scene:4: material 'm' is defined twice" $'gf-scene 1\n'"$CAM"$'\nmaterial m\nmaterial m'
badscene upcam "upcam.scene:2: camera: 'up' must not be parallel" $'gf-scene 1\ncamera eye 0 0 4 target 0 0 0 up 0 0 1'
badscene quote "quote.scene:3: unterminated quoted word" $'gf-scene 1\n'"$CAM"$'\nobject a gfp "a b'
badscene nogfp "nogfp.scene:3: object 'a' needs 'gfp PATH'" $'gf-scene 1\n'"$CAM"$'\nobject a mesh a.obj'
badscene missing "missing.gfp" $'gf-scene 1\n'"$CAM"$'\nobject a gfp missing.gfp\ninstance a'
printf 'gf-scene 1\n%s\n' "$CAM" >binary.scene
printf '\0\0\0' >>binary.scene
set +e
"$V" binary.scene --snapshot b.png >/dev/null 2>err.txt; rc=$?
set -e
[ $rc = 1 ] && grep -q "NUL byte" err.txt && ok || bad "NUL byte: rc=$rc"
set +e
"$V" no-such.scene --snapshot b.png >/dev/null 2>err.txt; rc=$?
set -e
[ $rc = 1 ] && grep -q "^gf-view: no-such.scene" err.txt && ok || bad "missing scene: rc=$rc"

# ---- Objects through the pipeline ------------------------------------------------
for t in gf-param gf-gimage gf-field gf-pack; do
  if [ ! -x "$GF_BIN/$t" ]; then
    echo "cmd_view: $t is not built: skipping the rendering checks"
    echo "cmd_view: $pass passed, $fail failed"
    [ $fail = 0 ] || exit 1
    exit 77
  fi
done
build() { # name mesh
  "$GF_BIN/gf-param" -q "$2" -o "obj/$1.uv.obj"
  "$GF_BIN/gf-gimage" -q --size 65 "obj/$1.uv.obj" -o "obj/$1.exr"
  "$GF_BIN/gf-field" -q --n 12 "obj/$1.exr" -o "obj/$1.field.exr"
  "$GF_BIN/gf-pack" -q "obj/$1.exr" "obj/$1.field.exr" -o "obj/$1.gfp"
}
build ball "$M/ball.obj" && build spot "$GF_TEST_DATA/closed-spot.obj" && build bowl "$M/bowl.obj" &&
  ok || bad "building the objects"

head() { # [camera statement]
  cat <<EOF
gf-scene 1
${1:-camera eye 0 0.9 4.6 target 0 0 0 up 0 1 0 fov 40}
size 128 128
background 0.16 0.2 0.28
ambient 0.12 0.12 0.14
light direction 0.4 1 0.7 color 0.85 0.85 0.8
light direction -0.6 0.4 -0.5 color 0.25 0.25 0.3
material chrome diffuse 0.9 0.9 0.92 mirror 0.85
material coral diffuse 0.85 0.35 0.28
material leaf diffuse 0.35 0.7 0.3
object ball gfp obj/ball.gfp mesh $M/ball.obj
object spot gfp obj/spot.gfp mesh $GF_TEST_DATA/closed-spot.obj
object bowl gfp obj/bowl.gfp mesh $M/bowl.obj
EOF
}
{ head; cat <<'EOF'; } >mirror.scene
depth 2
instance ball material chrome
instance spot material coral scale 0.8 rotate 0 1 0 -90 translate 1.8 -0.2 0
instance spot material leaf scale 0.8 rotate 0 1 0 120 translate -1.5 -0.2 -1
EOF
{ head; cat <<'EOF'; } >glass.scene
depth 4
material glass glass 1.5 tint 0.95 0.97 1
instance ball material glass scale 0.7 translate 0 -0.1 0.9
instance spot material coral scale 0.8 translate -0.5 -0.2 -1.2
instance spot material leaf scale 0.8 rotate 0 1 0 90 translate 0.8 -0.2 -1.5
EOF
{ head 'camera eye 0 2.2 3.2 target 0 -0.3 0 up 0 1 0 fov 40'; cat <<'EOF'; } >bowl.scene
depth 3
material selfchrome diffuse 0.9 0.9 0.92 mirror 0.85 self
instance bowl material selfchrome scale 1.2 rotate 1 0 0 -90
instance spot material coral scale 0.5 rotate 0 1 0 20 translate 0 0.1 0.3
EOF
{ head; cat <<'EOF'; } >balls.scene
depth 3
instance ball material chrome scale 0.9 translate -1.05 0 0
instance ball material chrome scale 0.9 translate 1.05 0 0
instance spot material coral scale 0.6 rotate 0 1 0 180 translate 0 -0.3 1.3
EOF

# compare SCENE LABEL OPTIONS...: --compare --json into out/LABEL.json
compare() {
  local scene=$1 label=$2
  shift 2
  if "$V" "$scene" --compare --json -q "$@" >"out/$label.json" 2>out/$label.err; then
    ok
  else
    bad "$label: gf-view --compare failed: $(cat out/$label.err)"
    echo '{}' >"out/$label.json"
  fi
}
check() { # label key min
  local v
  v=$(json "out/$1.json" "$2" 2>/dev/null || echo -1)
  ge "$v" "$3" && ok || bad "$1: $2 = $v, expected at least $3"
}

# The mirror ball against the geometry images' meshes, nearest and refine.
# Measured: nearest 40.1, refine 53.4 dB over the reflection pixels (linear,
# not run here, 42.1); diffuse pixels 100 dB (rasterization = ray casting).
for m in nearest refine; do
  compare mirror.scene "mirror-$m-gimage" --reference-gimage --lookup $m
done
check mirror-nearest-gimage psnr_reflection 35
check mirror-refine-gimage psnr_reflection 48
check mirror-refine-gimage psnr_diffuse 50
check mirror-refine-gimage kind_agreement 0.999
check mirror-refine-gimage reflection_pixels 2000
# Refinement is what makes the reflections nearly exact: 8 dB or more over nearest.
r=$(json out/mirror-refine-gimage.json psnr_reflection 2>/dev/null || echo 0)
n=$(json out/mirror-nearest-gimage.json psnr_reflection 2>/dev/null || echo 0)
ge "$r" "$(python3 -c "print($n + 8)")" && ok || bad "refine ($r dB) is not 8 dB above nearest ($n dB)"
# Against the original meshes (the geometry image's own error included).
# Measured: psnr 42.4, reflection 44.7 dB.
compare mirror.scene mirror-refine-mesh --snapshot out/mirror.png --save-reference out/mirror-ref.png \
  --save-diff out/mirror-diff.png
check mirror-refine-mesh psnr 37
check mirror-refine-mesh psnr_reflection 38
check mirror-refine-mesh kind_agreement 0.99
[ -s out/mirror.png ] && [ -s out/mirror-ref.png ] && [ -s out/mirror-diff.png ] && ok || bad "snapshots not written"

# Refraction through glass (depth 4). Measured: 100 dB over the reflection
# pixels, 87 dB over the image (refine, gimage): the exit found exactly.
compare glass.scene glass-refine-gimage --reference-gimage
check glass-refine-gimage psnr_reflection 45
check glass-refine-gimage psnr 45
# Self-reflection of a concave mirror. Measured: 43.7 dB (refine, gimage).
compare bowl.scene bowl-refine-gimage --reference-gimage
check bowl-refine-gimage psnr_reflection 39
# Two balls reflecting each other: the second-level reflections (depth 3)
# must be there. Measured: 65.6 dB.
compare balls.scene balls-refine-gimage --reference-gimage
check balls-refine-gimage psnr_reflection 55

# Depth and self change the picture; determinism; instancing shares memory.
"$V" balls.scene -q --snapshot out/d1.png --depth 1
"$V" balls.scene -q -o out/d3.png
! cmp -s out/d1.png out/d3.png && ok || bad "depth 1 and depth 3 give the same picture"
sed 's/ self$//' bowl.scene >noself.scene
"$V" bowl.scene -q --snapshot out/self.png --size 64x64
"$V" noself.scene -q --snapshot out/noself.png --size 64x64
! cmp -s out/self.png out/noself.png && ok || bad "self makes no difference"
"$V" balls.scene -q --reference --snapshot out/r1.png -j 1
"$V" balls.scene -q --reference --snapshot out/r2.png -j 2
cmp -s out/r1.png out/r2.png && ok || bad "the reference depends on the thread count"
"$V" balls.scene -q --snapshot out/x.png --json --frames 3 >out/frames.json
check frames frames 3
check frames fps 0.0001
cmp -s out/d3.png out/x.png && ok || bad "two renders of one scene differ"
grep -v 'instance ball' balls.scene >one.scene
echo 'instance ball material chrome scale 0.9 translate -1.05 0 0' >>one.scene
"$V" one.scene -q --snapshot out/one.png --size 32x32 --json >out/one.json
[ "$(json out/one.json gpu_bytes)" = "$(json out/frames.json gpu_bytes)" ] && ok ||
  bad "two instances of one object take more texture memory than one"
# A threshold that is not met fails the command (exit 1).
set +e
"$V" mirror.scene -q --compare --min-psnr 99 --size 32x32 >/dev/null 2>err.txt; rc=$?
set -e
[ $rc = 1 ] && grep -q "below --min-psnr" err.txt && ok || bad "--min-psnr 99 did not fail: rc=$rc"
# The reference needs the original meshes.
sed "s|mesh $M/ball.obj||" mirror.scene >nomesh.scene
set +e
"$V" nomesh.scene -q --reference --snapshot out/nomesh.png 2>err.txt; rc=$?
set -e
[ $rc = 1 ] && grep -q "has no 'mesh' clause" err.txt && [ ! -e out/nomesh.png ] && ok ||
  bad "no mesh clause: rc=$rc"
# A corrupt .gfp is a clear error.
cp obj/ball.gfp obj/bad.gfp
printf 'XXXX' | dd of=obj/bad.gfp bs=1 seek=200 conv=notrunc 2>/dev/null
sed 's|obj/ball.gfp|obj/bad.gfp|' mirror.scene >corrupt.scene
set +e
"$V" corrupt.scene -q --snapshot out/corrupt.png 2>err.txt; rc=$?
set -e
[ $rc = 1 ] && grep -q "bad.gfp" err.txt && [ ! -e out/corrupt.png ] && ok || bad "corrupt gfp: rc=$rc: $(cat err.txt)"

# The window, under a virtual X server (frames drawn, then it closes).
if command -v xvfb-run >/dev/null 2>&1; then
  xvfb-run -a "$V" mirror.scene -q --exit-after 2 --size 96x96 2>err.txt && ok ||
    bad "window under xvfb-run: $(cat err.txt)"
else
  echo "cmd_view: no xvfb-run: window not tested"
fi

echo "cmd_view: $pass passed, $fail failed"
[ $fail = 0 ]
