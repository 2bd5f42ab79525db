#!/bin/bash
# Issue 14: the scene decides what it needs. gf-view --plan (which objects'
# fields a ray can look up), a field the plan leaves out changes no pixel
# (byte-identical pictures with and without it, and it is not uploaded), a
# scene that needs a field its .gfp lacks is refused (one line naming the
# object and the scene line, exit 1). Small: 33x33 and 17x17 images, n = 4
# and 6, 48x48 pictures.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_plan
need_tools gf-param gf-gimage gf-field gf-pack gf-view
B=$GF_BIN
M=$GF_SRC/examples/meshes

"$B/gf-param" -q "$M/torus.obj" -o torus.uv.obj
"$B/gf-gimage" -q --size 33 torus.uv.obj -o torus.exr
"$B/gf-param" -q "$M/floor.obj" -o floor.uv.obj
"$B/gf-gimage" -q --size 17 floor.uv.obj -o floor.exr

# ---- The objects: the torus with a field and without -----------------------------
mkdir -p with without
"$B/gf-field" -q --n 4 floor.exr -o floor.field.exr
for d in with without; do
  "$B/gf-pack" -q floor.exr floor.field.exr -o $d/floor.gfp
done
"$B/gf-field" -q --n 6 torus.exr -o torus.field.exr
"$B/gf-pack" -q torus.exr torus.field.exr -o with/torus.gfp
"$B/gf-pack" -q torus.exr -o without/torus.gfp

scene() { # name, material clauses of the torus, more lines
  cat >"$1.scene" <<SCENE
gf-scene 1
camera eye 0 1.6 3 target 0 0 0 up 0 1 0 fov 40
depth 2
lookup refine
light direction 0.4 1 0.7 color 0.9 0.9 0.9
material chrome diffuse 0.9 0.9 0.9 $2
material floor diffuse 0.6 0.5 0.4
object torus gfp torus.gfp
object floor gfp floor.gfp
instance floor material floor scale 3 translate 0 -0.45 0
instance torus material chrome rotate 1 0 0 -90
$3
SCENE
}
scene mirror "mirror 0.8" ""
scene self "mirror 0.8 self" ""
scene twice "mirror 0.8" "instance torus material chrome scale 0.3 translate 0 0.6 0"
scene shadow "mirror 0.8" "light direction -0.5 1 0.2 color 0.3 0.3 0.3 shadow"

# ---- --plan ------------------------------------------------------------------------
expect 0 "$B/gf-view" --plan mirror.scene
has "^object torus torus.gfp none - - " out.txt
has "^object floor floor.gfp field refine 0.003500 reflected .* line 11$" out.txt
expect 0 "$B/gf-view" --plan --json mirror.scene
cp out.txt plan.json
check plan.json "[o['field'] for o in d['objects']] == [False, True]" \
  "d['objects'][1]['target_error'] == 0.0035" "d['objects'][1]['by_line'] == 11" \
  "d['objects'][0]['line'] == 8"
expect 0 "$B/gf-view" --plan self.scene
has "^object torus torus.gfp field refine .* self: .* line 11$" out.txt
expect 0 "$B/gf-view" --plan twice.scene
has "^object torus torus.gfp field refine .* reflected .* line 1[12]$" out.txt
expect 0 "$B/gf-view" --plan shadow.scene
has "^object torus torus.gfp field .* shadow" out.txt
expect 0 "$B/gf-view" --plan mirror.scene --depth 0
has "^object floor floor.gfp none" out.txt
expect 0 "$B/gf-view" --plan mirror.scene --lookup linear
has "^object floor floor.gfp field linear 0.100000" out.txt
expect 0 "$B/gf-view" --plan self.scene --lookup bvh
has "^object torus torus.gfp none - - lookup bvh" out.txt
expect_msg 2 "renders nothing" "$B/gf-view" --plan mirror.scene --snapshot x.png
absent x.png
# --plan reads no .gfp: it works where none exists.
expect 0 "$B/gf-view" --plan mirror.scene --assets no-such-folder

# ---- A field the plan leaves out changes no pixel ---------------------------------
for d in with without; do
  expect 0 "$B/gf-view" mirror.scene --assets $d --size 48x48 --snapshot $d.png --json -q
  cp out.txt $d.json
done
if cmp -s with.png without.png; then ok; else bad "mirror.scene: with and without the torus' field differ"; fi
# Neither uploads it: the same GL memory for fields (the floor's alone).
check with.json "d['gpu_bytes_fields'] == json.load(open('without.json'))['gpu_bytes_fields']"
# Where the plan needs it (self), it is uploaded: more field memory.
expect 0 "$B/gf-view" self.scene --assets with --size 48x48 --snapshot self.png --json -q
cp out.txt self.json
check self.json "d['gpu_bytes_fields'] > json.load(open('with.json'))['gpu_bytes_fields']"

# ---- A needed field the .gfp lacks: refused, one line, the object and the line ------
for s in self twice shadow; do
  expect_msg 1 "^gf-view: $s.scene:8: object 'torus': .*torus.gfp has no field" \
    "$B/gf-view" $s.scene --assets without --size 48x48 --snapshot $s-no.png
  [ "$(wc -l <err.txt)" = 1 ] && ok || bad "$s: the refusal is not one line: $(cat err.txt)"
  absent $s-no.png
done

cmd_end
