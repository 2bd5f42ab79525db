#!/bin/bash
# gf-view's `lookup bvh` (tools/gf-view/render_bvh.h): the exact BVH traversal
# in the GL fragment shader against the exact CPU reference, on a scene with
# mirrors that reflect each other (depth 2) and several instances of each
# object; its GL memory report; bad input for the new keyword and option.
# Objects: small meshes of examples/meshes through the pipeline (33x33
# geometry images, n = 8 fields); images 96x96.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_bvh_view
need_tools gf-param gf-gimage gf-field gf-pack gf-view
V="$GF_BIN/gf-view"
M="$GF_SRC/examples/meshes"
rm -rf obj && mkdir obj
for o in ball torus floor; do
  "$GF_BIN/gf-param" -q "$M/$o.obj" -o obj/$o.uv.obj
  "$GF_BIN/gf-gimage" -q --size 33 obj/$o.uv.obj -o obj/$o.exr
  "$GF_BIN/gf-field" -q --n 8 obj/$o.exr -o obj/$o.field.exr
  "$GF_BIN/gf-pack" -q obj/$o.exr obj/$o.field.exr -o obj/$o.gfp
done
scene() { # NAME, then extra lines; the objects with (mesh=1) or without their meshes
  {
    cat <<S
gf-scene 1
assets obj
camera eye 0 1.6 5.5 target 0 0 0 fov 40
size 96 96
depth 2
lookup bvh
background 0.16 0.2 0.28
light direction 0.4 1 0.7 color 0.9 0.9 0.85
material chrome diffuse 0.9 0.9 0.92 mirror 0.85
material red diffuse 0.8 0.25 0.2
material green diffuse 0.3 0.7 0.3
material floor diffuse 0.55 0.53 0.48
S
    for o in ball torus floor; do
      if [ "$2" = 1 ]; then echo "object $o gfp $o.gfp mesh $M/$o.obj"; else echo "object $o gfp $o.gfp"; fi
    done
    cat <<S
instance floor material floor scale 4 translate 0 -1 0
instance ball material chrome translate -0.9 0 0
instance ball material chrome scale 0.7 translate 0.9 -0.3 0.3
instance torus material red scale 0.6 rotate 1 0 0 60 translate 0 -0.5 1.4
instance torus material green scale 0.6 translate 0 0.2 -1.6
S
    [ $# -lt 3 ] || printf '%s\n' "$3"
  } >"$1.scene"
}
scene mesh 1
scene gimage 0

# ---- Against the exact reference ------------------------------------------------
# The BVH shader traces the reference's own triangles (the meshes), so only
# float precision separates them: measured with llvmpipe 89.5 dB over all
# pixels and 100 dB (identical) over the 2461 reflection pixels (at 128x128:
# 100 and 100; the nearest lookup of the same fields: 31 and 29 dB).
expect 0 "$V" mesh.scene --compare --json -q --min-psnr 85 --min-reflection-psnr 85 -o bvh.png
cp out.txt bvh.json
check bvh.json "d['lookup'] == 'bvh'" "d['reflection_pixels'] > 1000" "d['kind_agreement'] > 0.999" \
  "d['psnr'] >= 85" "d['psnr_reflection'] >= 85" "d['gpu_bytes_bvh'] > 0"
[ -s bvh.png ] && ok || bad "no snapshot"
# Objects without a mesh clause: the geometry images' triangles, the mesh the
# reference traces under --reference-gimage; measured 100 and 100 dB (at
# 128x128 two pixels on the floor's cut, where the rasterized first hit and
# the reference's ray part, bring the whole image to 47.7 dB; the reflection
# pixels 84.5 dB).
expect 0 "$V" gimage.scene --compare --reference-gimage --json -q
cp out.txt gimage.json
check gimage.json "d['psnr'] >= 85" "d['psnr_reflection'] >= 85" "d['kind_agreement'] > 0.999"
# --lookup overrides the scene's bvh: the field, and no BVH memory.
expect 0 "$V" mesh.scene --lookup refine --json -q -o refine.png
cp out.txt refine.json

# ---- GL memory ---------------------------------------------------------------------
# The BVH's textures: 48 B a triangle (36 B of corners, 12 B of vertex
# indices), 12 B a vertex normal, 32 B a node (at least T / 2 nodes for
# leaves of at most 4), each texture padded to less than one more row.
T=$(cat "$M"/{ball,torus,floor}.obj | grep -c '^f ')
NV=$(cat "$M"/{ball,torus,floor}.obj | grep -c '^v ')
check bvh.json "d['gpu_bytes_bvh'] >= 48 * $T + 12 * $NV + 32 * ($T // 2)" \
  "d['gpu_bytes_bvh'] <= 48 * $T + 12 * $NV + 64 * $T + 4 * 16 * 4096"
# The total holds it; the field lookups have none.
python3 - bvh.json refine.json <<'PY' && ok || bad "the BVH's memory is not in the total"
import json, sys
b, r = (json.load(open(f)) for f in sys.argv[1:])
assert r['lookup'] == 'refine' and r['gpu_bytes_bvh'] == 0, r
parts = b['gpu_bytes_bvh'] + b['gpu_bytes_gimages'] + b['gpu_bytes_fields']
assert parts <= b['gpu_bytes'] <= parts + 1000000, b
PY

# ---- Bad input ------------------------------------------------------------------------
expect_msg 2 "refine or bvh" "$V" mesh.scene --lookup bvh2 -o x.png
absent x.png
sed 's/^lookup bvh$/lookup bvhh/' mesh.scene >badkw.scene
expect_msg 1 "badkw.scene:6: lookup: 'bvhh' is not nearest, linear, refine or bvh" "$V" badkw.scene -o x.png
absent x.png
sed "s|mesh $M/torus.obj|mesh missing.obj|" mesh.scene >nomesh.scene
expect_msg 1 "missing.obj" "$V" nomesh.scene -o x.png
absent x.png
# A mesh cut short in a number.
head -c 2000 "$M/torus.obj" >trunc.obj
printf 'f 1 2 99999\n' >>trunc.obj
sed "s|mesh $M/torus.obj|mesh $PWD/trunc.obj|" mesh.scene >trunc.scene
expect_msg 1 "trunc.obj" "$V" trunc.scene -o x.png
absent x.png
cmd_end
