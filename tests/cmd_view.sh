#!/bin/bash
# gf-view: usage and bad input; then the objects of the example scenes built
# through the whole pipeline (gf-param, gf-gimage, gf-field, gf-pack, small)
# and every example scene rendered headless (EGL, llvmpipe without a GPU),
# each GL image compared with the exact reference renderer of the same scene
# and camera:
#  - against the original meshes (--reference): the truth, with thresholds
#    over the whole image and over the reflection pixels;
#  - against the geometry images' own meshes (--reference-gimage), which
#    isolates the field lookup;
# the second-level reflection of two-balls, the GL limits, the memory
# report, and the window's input handling under xvfb-run.
# Thresholds hold at 96x96 with 65x65 geometry images and n = 12 fields,
# the sizes this test builds (measured values are in the comments).
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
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

# want DESCRIPTION EXPRESSION [VALUE]: a check on the JSON outputs, Python
# over j('LABEL') (out/LABEL.json), evaluated with all the others by one
# python3 at the end (starting python for each check costs more than the
# renders on a loaded 2-core machine).
: >checks.txt
want() { printf '%s\t%s\t%s\n' "$1" "$2" "${3:-None}" >>checks.txt; }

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
"$V" a.scene --play tab,jump >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && grep -q -- "--play: 'jump' is not an event" err.txt && ok || bad "bad --play: rc=$rc"
"$V" a.scene --play tab --snapshot x.png >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && grep -q "are for the window" err.txt && ok || bad "--play with --snapshot: rc=$rc"
"$V" a.scene --max-texture-size 0 --snapshot x.png >/dev/null 2>err.txt; rc=$?
[ $rc = 2 ] && ok || bad "bad --max-texture-size: rc=$rc"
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

# ---- The example scenes' objects through the pipeline ----------------------------
for t in gf-param gf-gimage gf-field gf-pack; do
  if [ ! -x "$GF_BIN/$t" ]; then
    skip_all "$t is not built: the rendering checks skipped"
  fi
done
# The objects of the example scenes (examples/Makefile builds them at 257x257 and
# n = 24), here at 65x65 (the floor 33x33) and n = 12: the thresholds below
# are for these sizes.
build() { # name mesh gimage-size
  "$GF_BIN/gf-param" -q "$2" -o "obj/$1.uv.obj"
  "$GF_BIN/gf-gimage" -q --size "$3" "obj/$1.uv.obj" -o "obj/$1.exr"
  "$GF_BIN/gf-field" -q --n 12 "obj/$1.exr" -o "obj/$1.field.exr"
  "$GF_BIN/gf-pack" -q "obj/$1.exr" "obj/$1.field.exr" -o "obj/$1.gfp"
}
D=$GF_TEST_DATA
build spot "$D/closed-spot.obj" 65 && build bob "$D/genus-bob.obj" 65 &&
  build devil "$D/disk-mannequin-devil.off" 65 && build ball "$M/ball.obj" 65 &&
  build torus "$M/torus.obj" 65 && build bowl "$M/bowl.obj" 65 && build floor "$M/floor.obj" 33 &&
  ok || bad "building the objects"
# The scenes of tests/data/scenes: the example scenes as they were before
# issue 16's shading (a constant background, plain floors, no shadows), whose
# thresholds isolate the lookup; tests/cmd_shading.sh measures the shading,
# and cmd_examples renders examples/scenes themselves.
E="$GF_SRC/tests/data/scenes"
S=96x96 # every check below holds at this size; none needs 512x512

# compare SCENE LABEL OPTIONS...: gf-view --compare --json into out/LABEL.json
compare() {
  local scene=$1 label=$2
  shift 2
  if "$V" "$scene" --assets obj --size $S --compare --json -q "$@" >"out/$label.json" \
    2>"out/$label.err"; then
    ok
  else
    bad "$label: gf-view --compare failed: $(cat "out/$label.err")"
    echo '{}' >"out/$label.json"
  fi
}
check() { # label key min
  want "$1: $2 expected at least $3" "j('$1')['$2'] >= $3" "j('$1')['$2']"
}

# ---- Every example scene against the exact reference of its original meshes -------
# The GL image (refine, the scenes' lookup) against the CPU ray tracer of the
# ORIGINAL meshes, same scene and camera. Thresholds 1.5 dB below what was
# measured (in brackets, 96x96, 65x65 geometry images, n = 12; release
# build, llvmpipe): the whole image, then the reflection
# pixels (those both renderers see first on a mirror or glass); the first
# surface must be of the same kind in 99.7% of the pixels (measured 99.84 to
# 99.98%), and the count of reflection pixels within 3% of the measured one.
# The whole image's error is mostly the 65x65 geometry images' own
# approximation of the meshes (diffuse pixels: 32-36 dB).
# expect_in DIR PREFIX SCENE PSNR-MIN REFLECTION-MIN REFLECTION-PIXELS [options]:
# DIR/SCENE.scene against its reference, labelled PREFIX+SCENE.
expect_in() {
  local dir=$1 scene=$3 label=$2$3 psnr=$4 refl=$5 pixels=$6
  shift 6
  compare "$dir/$scene.scene" "$label" --snapshot "out/$label.png" \
    --save-reference "out/$label-ref.png" "$@"
  check "$label" psnr "$psnr"
  check "$label" psnr_reflection "$refl"
  check "$label" kind_agreement 0.997
  want "$label: reflection_pixels within 3% of $pixels" \
    "abs(j('$label')['reflection_pixels'] - $pixels) <= 0.03 * $pixels" "j('$label')['reflection_pixels']"
}
expect() { expect_in "$E" "" "$@"; } # scene psnr-min reflection-min reflection-pixels [options]
expect heads-torus 33 36 2914 # [34.44, 37.45]
expect heads-ball 35 45 1599  # [36.49, 46.84]
# --min-reflection-psnr below the measured value passes (the failing side is
# checked further down).
expect two-balls 36 51.5 3774 --min-reflection-psnr 51.5 # [37.70, 53.22]
expect face-face 30 26 1806   # [31.77, 27.85]: the devil's fine detail is beyond 65x65
expect glass-ball 40.5 36 1387 # [42.15, 37.82]
expect concave-bowl 40 38 2461 # [41.53, 39.51]

# ---- The example scenes themselves (issue 16's shading) -------------------------
# Checkered floors, highlights, shadows and the sky: a normal a little off in
# a mirror shows a checker edge elsewhere, which at 96x96 and one sample a
# pixel flips whole pixels, so these thresholds are lower than the plain
# scenes' above (cmd_shading measures each shading feature at 256x256).
X="$GF_SRC/examples/scenes"
expect_example() { expect_in "$X" ex- "$@"; }
expect_example heads-torus 32 27.5 1494  # [33.59, 29.12]
expect_example heads-ball 34.5 29.7 1200 # [36.11, 31.23]
expect_example two-balls 34.5 30.4 2351  # [36.03, 31.93]
expect_example face-face 26 21 2781      # [27.54, 22.63]
expect_example glass-ball 35.7 30.4 1387 # [37.21, 31.98]
expect_example concave-bowl 37 34.7 2153 # [38.55, 36.25]
expect_example ball-head 32.7 26.8 2085  # [34.23, 28.30]

# ---- The lookup's error alone: against the geometry images' own meshes -----------
# Rasterizing the geometry image is exact (diffuse pixels 100 dB, the value
# gf-view gives identical pixels), so what is left is the field lookup.
# Refine finds the exact hits: heads-ball, two-balls and glass-ball measure
# 100 dB over the reflection pixels, every pixel equal to the reference's
# (one pixel off by one level in 1600 would be 85 dB), so the threshold 97
# asks for exactly that. Measured otherwise: heads-ball nearest 36.79,
# concave-bowl 39.58 (self-reflection: the second bounce inside the bowl).
for m in nearest refine; do
  compare "$E/heads-ball.scene" "heads-ball-$m-gimage" --reference-gimage --lookup $m
done
check heads-ball-nearest-gimage psnr_reflection 35 # [36.79]
check heads-ball-refine-gimage psnr_reflection 97  # [100]
check heads-ball-refine-gimage psnr_diffuse 97     # [100]
check heads-ball-refine-gimage kind_agreement 1    # [1]
# Refinement is what makes the reflections exact: 60 dB or more over nearest [63.2].
want "refine is 60 dB above nearest over the reflection pixels" \
  "j('heads-ball-refine-gimage')['psnr_reflection'] >= j('heads-ball-nearest-gimage')['psnr_reflection'] + 60"
compare "$E/two-balls.scene" two-balls-gimage --reference-gimage
check two-balls-gimage psnr_reflection 97 # [100]
compare "$E/glass-ball.scene" glass-ball-gimage --reference-gimage
check glass-ball-gimage psnr_reflection 97 # [100]
compare "$E/concave-bowl.scene" concave-bowl-gimage --reference-gimage
check concave-bowl-gimage psnr_reflection 38 # [39.58]

# ---- The second-level reflection of two-balls -------------------------------------
# At depth 1 a ray reflected off one ball that hits the other sees only that
# ball's diffuse part; from depth 2 on it sees what the other ball reflects,
# among it the first ball: the pixels where the reference changes between
# depth 1 and the scene's depth 3 are those second-level (and deeper)
# reflections (each differs there by more than 30 in the sum of its |RGB|
# differences). They must be there, and the GL image must show them: in 85%
# of those pixels it must be within 30 of the depth-3 reference (so not the
# depth-1 picture), and the GL at depth 1 within 30 of the depth-1 reference.
# A fraction, not a PSNR: a few pixels on the reflected ball's silhouette
# would rule a PSNR over so small a set. Measured at 96x96: 108 pixels, 99.07%
# and 97.22% (1 and 3 pixels off); the thresholds allow 100 pixels, 3 and 5
# off (at 160x160: 290 pixels, 98.3% and 99.3%).
"$V" "$E/two-balls.scene" --assets obj --size $S -q --reference --depth 1 --snapshot out/two-balls-ref-d1.png
"$V" "$E/two-balls.scene" --assets obj --size $S -q --depth 1 --snapshot out/two-balls-d1.png
cat >png_masked.py <<'PY'
# png_masked.py REF_A REF_B GL_B GL_A: decodes 8-bit RGB PNGs (any filter);
# over the pixels where REF_A and REF_B differ by more than 30 (the sum of
# |RGB| differences), prints their count, the fraction where GL_B is within
# 30 of REF_B and the fraction where GL_A is within 30 of REF_A.
import sys
from png_rgb import read_rgb as read
ims = [read(p) for p in sys.argv[1:5]]
(w, h, ra), (_, _, rb), (_, _, gb), (_, _, ga) = ims
assert all(i[0] == w and i[1] == h for i in ims)
def near(x, y, p):
    return sum(abs(x[3 * p + k] - y[3 * p + k]) for k in range(3)) <= 30
mask = [p for p in range(w * h) if not near(ra, rb, p)]
def frac(x, y):
    return sum(1 for p in mask if near(x, y, p)) / max(1, len(mask))
print('{"pixels": %d, "gl": %.4f, "gl_depth1": %.4f}' % (len(mask), frac(gb, rb), frac(ga, ra)))
PY
PYTHONPATH="$GF_SRC/tests/support" python3 png_masked.py out/two-balls-ref-d1.png out/two-balls-ref.png \
  out/two-balls.png out/two-balls-d1.png >out/second.json || echo '{}' >out/second.json
echo "cmd_view: two-balls second-level reflection: $(cat out/second.json)"
check second pixels 100    # [108]
check second gl 0.97       # [0.9907]
check second gl_depth1 0.95 # [0.9722]

# ---- Self-reflection, determinism, instancing, thresholds, bad input --------------
sed 's/ self$//' "$E/concave-bowl.scene" >noself.scene
"$V" "$E/concave-bowl.scene" --assets obj -q --snapshot out/self.png --size 48x48
"$V" noself.scene --assets obj -q --snapshot out/noself.png --size 48x48
! cmp -s out/self.png out/noself.png && ok || bad "self makes no difference"
"$V" "$E/two-balls.scene" --assets obj -q --reference --snapshot out/r1.png --size 32x32 -j 1
"$V" "$E/two-balls.scene" --assets obj -q --reference --snapshot out/r2.png --size 32x32 -j 2
cmp -s out/r1.png out/r2.png && ok || bad "the reference depends on the thread count"
# -o is --snapshot: the same picture as the --compare run's --snapshot.
"$V" "$E/two-balls.scene" --assets obj -q -o out/x.png --size $S --json --frames 3 >out/frames.json
want "frames: 3 drawn" "j('frames')['frames'] == 3" "j('frames')['frames']"
# Timings are not asserted; the report's own arithmetic is: fps is 1000 over
# the median frame time in ms.
want "frames: fps = 1000 / frame_ms" \
  "abs(j('frames')['fps'] * j('frames')['frame_ms'] - 1000) <= 1e-6" "(j('frames')['fps'], j('frames')['frame_ms'])"
cmp -s out/two-balls.png out/x.png && ok || bad "-o and --snapshot give different pictures"
# The memory a scene takes: reported, split, and shared by instances.
F="j('frames')"
want "memory: geometry images and fields, within the total" \
  "0 < $F['gpu_bytes_gimages'] and 0 < $F['gpu_bytes_fields'] and $F['gpu_bytes_gimages'] + $F['gpu_bytes_fields'] <= $F['gpu_bytes']" "$F"
# Four objects (ball, spot, bob, floor) of n = 12, sparse (formats/gfp.md 1.2):
# the stored 8x8 tiles (4 bytes an entry) and the 108x108 index of each
# (4 bytes a tile), at most a texture row more (measured 8961024 with all
# four; the dense tables took 4 * 864^2 * 4 = 11943936).
for o in ball spot bob floor; do
  "$GF_BIN/gf-inspect" --json "obj/$o.gfp" >"out/gfp-$o.json" 2>/dev/null || echo '{}' >"out/gfp-$o.json"
done
T="sum(256 * j('gfp-' + o)['tiles_stored'] + 4 * j('gfp-' + o)['tiles'] for o in ('ball', 'spot', 'bob', 'floor'))"
want "memory: the fields take what they hold" \
  "0 < $F['gpu_bytes_fields'] <= $T + 2 * 4 * 16384 and $T < 4 * 864 * 864 * 4" "($F['gpu_bytes_fields'], $T)"
# (A third instance, not a second removed: with one ball left, no other
# mirror would look its field up, and gf-view would not upload it.)
sed -e "s|\.\./\.\./\.\./examples/meshes|$M|" -e "s|mesh \.\./|mesh $D/|" "$E/two-balls.scene" >one.scene
echo 'instance ball material gold scale 0.5 translate 0 1.5 -3' >>one.scene
"$V" one.scene --assets obj -q --snapshot out/one.png --size 32x32 --json >out/one.json
want "a third instance of one object takes no memory" \
  "j('one')['gpu_bytes'] == $F['gpu_bytes']" "(j('one')['gpu_bytes'], $F['gpu_bytes'])"
grep -q 'GL memory: .* MB (geometry images' out/heads-ball.err 2>/dev/null ||
  "$V" "$E/heads-ball.scene" --assets obj --snapshot out/m.png --size 16x16 2>&1 | grep -q 'GL memory: .* MB (geometry images' &&
  ok || bad "the GL memory is not on stderr"
# The GL's limits: a scene whose fields do not fit the textures is refused.
set +e
"$V" "$E/two-balls.scene" --assets obj -q --snapshot out/limit.png --size 16x16 \
  --max-texture-size 1024 2>err.txt
rc=$?
set -e
[ $rc = 1 ] && grep -q "do not fit a 1024x1024 texture (GL_MAX_TEXTURE_SIZE)" err.txt &&
  [ ! -e out/limit.png ] && ok || bad "a field over the texture limit: rc=$rc: $(cat err.txt)"
"$V" "$E/two-balls.scene" --assets obj -q --snapshot out/limit.png --size 16x16 --max-texture-size 2048 &&
  ok || bad "the scene does not fit 2048x2048 textures"
# A threshold that is not met fails the command (exit 1).
set +e
"$V" "$E/two-balls.scene" --assets obj -q --compare --min-psnr 99 --size 16x16 >/dev/null 2>err.txt
rc=$?
set -e
[ $rc = 1 ] && grep -q "below --min-psnr" err.txt && ok || bad "--min-psnr 99 did not fail: rc=$rc"
# Likewise over the reflection pixels alone (measured 53.2 dB at 96x96).
set +e
"$V" "$E/two-balls.scene" --assets obj -q --compare --min-reflection-psnr 99 --size 16x16 >/dev/null 2>err.txt
rc=$?
set -e
[ $rc = 1 ] && grep -q "two-balls.scene: reflection PSNR [0-9.]* dB is below --min-reflection-psnr 99.00" err.txt &&
  [ "$(wc -l <err.txt)" = 1 ] && ok || bad "--min-reflection-psnr 99 did not fail: rc=$rc: $(cat err.txt)"
# The reference needs the original meshes.
sed -e "s|mesh \.\./\.\./\.\./examples/meshes/ball.obj||" -e "s|\.\./\.\./\.\./examples/meshes|$M|" \
  -e "s|mesh \.\./|mesh $D/|" "$E/two-balls.scene" >nomesh.scene
set +e
"$V" nomesh.scene --assets obj -q --reference --snapshot out/nomesh.png --size 16x16 2>err.txt
rc=$?
set -e
[ $rc = 1 ] && grep -q "has no 'mesh' clause" err.txt && [ ! -e out/nomesh.png ] && ok ||
  bad "no mesh clause: rc=$rc: $(cat err.txt)"
# A corrupt .gfp is a clear error.
mkdir -p corrupt
cp obj/*.gfp corrupt/
printf 'XXXX' | dd of=corrupt/ball.gfp bs=1 seek=200 conv=notrunc 2>/dev/null
set +e
"$V" "$E/two-balls.scene" --assets corrupt -q --snapshot out/corrupt.png --size 16x16 2>err.txt
rc=$?
set -e
[ $rc = 1 ] && grep -q "ball.gfp" err.txt && [ ! -e out/corrupt.png ] && ok || bad "corrupt gfp: rc=$rc: $(cat err.txt)"

# ---- The window, under a virtual X server ------------------------------------------
# --play replays input through the window's own handlers, one event a frame:
# a frame is drawn only for an event that changes something (Tab selects,
# '2' is the depth already, Shift-Tab selects back: no frame), so 1 + 7
# frames; the title shows the lookup, the depth, the selected instance and
# the frame time; L switches the lookup (refine -> nearest), '1' sets the
# depth, Right moves the selected ball along the view's right, Shift-R and T
# rotate it, the drag and the wheel move the eye.
if command -v xvfb-run >/dev/null 2>&1; then
  if xvfb-run -a "$V" "$E/heads-ball.scene" --assets obj -q --size 64x64 --json \
    --play tab,right,l,2,1,drag:40:10,wheel:1,shift-r,t,shift-tab >out/window.json 2>err.txt; then
    ok
    python3 - out/window.json <<'PY' && ok || bad "window: $(cat out/window.json)"
import json, re, sys
w = json.load(open(sys.argv[1]))
# Frames the window system asked for (an expose) come on top.
assert w["frames"] - w["refresh_frames"] == 8 and w["events"] == 10, w
assert re.search(r" - nearest, depth 1, instance 0 \(floor\) - [0-9.]+ ms$", w["title"]), w["title"]
assert w["lookup"] == "nearest" and w["depth"] == 1 and w["selected"] == 0
ball = w["instances"][1]
assert ball["translate"][0] > 0.1, ball  # the ball stands at the origin in the scene
assert abs(ball["rotate"][0] - 1) > 1e-3, ball
assert abs(w["eye"][0] - 0.3) > 0.1, w["eye"]  # the drag orbited the eye
PY
  elif grep -q "built without GLFW" err.txt; then
    skip_part "gf-view was built without GLFW (libglfw3-dev): the window checks skipped"
  else
    bad "window under xvfb-run: $(cat err.txt)"
  fi
  if ! grep -q "built without GLFW" err.txt; then
    xvfb-run -a "$V" "$E/two-balls.scene" --assets obj -q --exit-after 2 --size 48x48 2>err.txt &&
      ok || bad "window under xvfb-run (--exit-after): $(cat err.txt)"
  fi
else
  skip_part "xvfb-run is not installed (xvfb): the window checks skipped"
fi

# The checks on the JSON outputs, all at once.
python3 - checks.txt >checks.out <<'PY' || echo "FAIL the checks did not run" >>checks.out
import json, sys
def j(label):
    try:
        return json.load(open("out/%s.json" % label))
    except (OSError, ValueError):
        return {}
for line in open(sys.argv[1]):
    desc, expr, value = line.rstrip("\n").split("\t")
    try:
        good = bool(eval(expr))
    except Exception as e:
        good, desc = False, "%s (%s)" % (desc, e)
    try:
        shown = eval(value)
    except Exception:
        shown = "?"
    print("ok" if good else "FAIL %s (value %s)" % (desc, shown))
PY
pass=$((pass + $(grep -c '^ok$' checks.out || true)))
fail=$((fail + $(grep -c '^FAIL' checks.out || true)))
grep '^FAIL' checks.out | sed 's/^FAIL /FAIL: /' >&2 || true

cmd_end
