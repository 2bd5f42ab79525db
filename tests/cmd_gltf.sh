#!/bin/bash
# glTF through the commands: gf-inspect reads what gltfpack and
# draco_transcoder wrote (tests/make_gltf.sh) with the OBJ's counts and
# topology, in text and --json; every malformed file in tests/bad/gltf fails
# with exit 1 and one stderr line naming the file and the JSON path.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_gltf
inspect=$GF_BIN/gf-inspect
gdir=${GF_GLTF_DIR:-}
bad=$GF_SRC/tests/bad/gltf

# key FILE NAME: the value of "NAME" in gf-inspect's one-line JSON.
key() {
  local v=${1#*\"$2\":}
  printf '%s' "${v%%[,\}]*}"
}

if [ -n "$gdir" ] && [ -f "$gdir/bob-noq.glb" ]; then
  "$inspect" --json "$GF_TEST_DATA/genus-bob.obj" >obj.json
  ref=$(<obj.json)
  for f in bob-noq.glb bob-q.glb bob-q.gltf bob-c.glb bob-draco.glb; do
    if "$inspect" --json "$gdir/$f" >g.json 2>err.txt; then
      got=$(<g.json)
      same=1
      for k in vertices faces edges components boundary_loops euler genus manifold oriented; do
        [ "$(key "$got" $k)" = "$(key "$ref" $k)" ] || { same=0; bad "$f: $k $(key "$got" $k), OBJ $(key "$ref" $k)"; }
      done
      [ "$(key "$got" format)" = '"gltf"' ] || { same=0; bad "$f: format $(key "$got" format)"; }
      [ $same = 1 ] && ok
    else
      bad "$f: gf-inspect failed: $(<err.txt)"
    fi
  done
  # Text summary, and standard input (a .glb holds its own data).
  if "$inspect" "$gdir/bob-c.glb" >out.txt 2>err.txt && grep -q "gltf mesh" out.txt; then ok; else bad "text summary: $(<err.txt)"; fi
  if "$inspect" - <"$gdir/bob-q.glb" >out.txt 2>err.txt; then ok; else bad "glb on stdin: $(<err.txt)"; fi
  # A .gltf on standard input cannot reach its .bin.
  rc=0
  "$inspect" - <"$gdir/bob-q.gltf" >out.txt 2>err.txt || rc=$?
  if [ $rc = 1 ] && grep -q "buffers\[0\].uri: 'bob-q.bin': external files are read only" err.txt; then ok; else bad "gltf on stdin: rc $rc $(<err.txt)"; fi
  # --mesh: by index and by a name the file lacks.
  if "$inspect" --mesh 0 "$gdir/bob-q.glb" >out.txt 2>err.txt && grep -q "vertices      5344" out.txt; then ok; else bad "--mesh 0: $(<err.txt)"; fi
  rc=0
  "$inspect" --mesh nosuch "$gdir/bob-q.glb" >out.txt 2>err.txt || rc=$?
  if [ $rc = 1 ] && [ "$(wc -l <err.txt)" = 1 ] && grep -q "bob-q.glb: --mesh 'nosuch': no mesh of that name" err.txt; then ok; else bad "--mesh nosuch: rc $rc $(<err.txt)"; fi
  rc=0
  "$inspect" --mesh 9 "$gdir/bob-q.glb" >out.txt 2>err.txt || rc=$?
  if [ $rc = 1 ] && grep -q "bob-q.glb: --mesh 9: the file has 1 meshes" err.txt; then ok; else bad "--mesh 9: rc $rc $(<err.txt)"; fi
  # An ill-formed value is a usage error (exit 2), in gf-param too.
  rc=0
  "$inspect" --mesh '' "$gdir/bob-q.glb" >out.txt 2>err.txt || rc=$?
  if [ $rc = 2 ] && grep -q -- "--mesh: '' is neither a mesh index nor a mesh name" err.txt; then ok; else bad "--mesh '': rc $rc $(<err.txt)"; fi
  rc=0
  "$GF_BIN/gf-param" -q --mesh 99999999999999999999 "$gdir/bob-q.glb" -o x.obj >out.txt 2>err.txt || rc=$?
  if [ $rc = 2 ] && grep -q -- "--mesh: index 99999999999999999999 is out of range" err.txt && [ ! -e x.obj ]; then ok; else bad "gf-param --mesh huge: rc $rc $(<err.txt)"; fi
  # gf-param writes a .glb that gltfpack (a real reader) loads with every
  # vertex of the OBJ it writes (seams apart).
  param=$GF_BIN/gf-param
  if [ -x "$param" ]; then
    if "$param" -q "$GF_TEST_DATA/genus-bob.obj" -o p.glb 2>err.txt && "$param" -q "$GF_TEST_DATA/genus-bob.obj" -o p.obj 2>>err.txt; then
      nv=$(grep -c '^v ' p.obj)
      if gltfpack -i p.glb -o rt.glb -noq -v >pack.txt 2>&1 && grep -q "^input: 1 mesh primitives (.* triangles, $nv vertices)" pack.txt; then ok; else bad "gltfpack on gf-param's .glb ($nv vertices): $(head -3 pack.txt)"; fi
    else
      bad "gf-param -o p.glb: $(<err.txt)"
    fi
  fi
else
  skip_part "no gltfpack/draco_transcoder output (make_gltf fixture)"
fi

# The base-colour texture of a glTF --texture-mesh colors the image, as
# --texture does (test_gltf compares the values); a bad image is one line
# naming the file and images[0], exit 1.
if [ -n "$gdir" ] && [ -f "$gdir/tex.glb" ]; then
  G=$GF_BIN/gf-gimage
  if "$G" -q --size 17 "$gdir/tex.obj" -o tex.exr --texture-mesh "$gdir/tex.glb" 2>err.txt &&
    "$inspect" --json tex.exr >tex.json 2>>err.txt; then
    check tex.json 'd["has_colors"] is True'
  else
    bad "gf-gimage --texture-mesh tex.glb: $(head -c 300 err.txt)"
  fi
  python3 - "$gdir/tex.gltf" "$gdir/tex.png" <<'PY'
import base64, json, sys
j = json.load(open(sys.argv[1]))
png = open(sys.argv[2], 'rb').read()
j['buffers'][0]['uri'] = 'data:application/octet-stream;base64,' + base64.b64encode(open(sys.argv[1][:-5] + '.bin', 'rb').read()).decode()
j['images'] = [{'uri': 'data:image/png;base64,' + base64.b64encode(png[:len(png) // 2]).decode()}]
json.dump(j, open('short.gltf', 'w'))
PY
  rc=0
  "$G" -q --size 17 "$gdir/tex.obj" -o bad.exr --texture-mesh short.gltf >out.txt 2>err.txt || rc=$?
  if [ $rc = 1 ] && [ "$(wc -l <err.txt)" = 1 ] && grep -q "short.gltf: images\[0\]: bad PNG" err.txt && [ ! -e bad.exr ]; then ok; else bad "short PNG: rc $rc $(<err.txt)"; fi
  rc=0
  "$G" -q --size 17 "$gdir/tex.obj" -o bad.exr --texture-mesh "$gdir/tex.obj" >out.txt 2>err.txt || rc=$?
  if [ $rc = 1 ] && grep -q "tex.obj: not a glTF file" err.txt; then ok; else bad "--texture-mesh OBJ alone: rc $rc $(<err.txt)"; fi
else
  skip_part "no textured glTF (make_gltf fixture)"
fi

# gf-param's .glb keeps its cut: gf-gimage gives it the very image (bytes,
# source hash included) it gives the .obj of the same run. The input's
# positions are multiples of 2^-16, so that they and the midpoints of split
# edges are exact in the .glb's float32.
python3 - "$GF_TEST_DATA/genus-bob.obj" >dy.obj <<'PY'
import sys
for line in open(sys.argv[1]):
    t = line.split()
    if t and t[0] == 'v':
        print('v %r %r %r' % tuple(round(float(x) * 65536) / 65536 for x in t[1:4]))
    elif t and t[0] == 'f':
        print('f ' + ' '.join(x.split('/')[0] for x in t[1:]))
PY
P=$GF_BIN/gf-param
G=$GF_BIN/gf-gimage
if "$P" -q dy.obj -o dy.obj.obj 2>err.txt && "$P" -q dy.obj -o dy.glb 2>>err.txt &&
  "$G" -q --size 65 dy.obj.obj -o from-obj.exr 2>>err.txt &&
  "$G" -q --size 65 --json dy.glb -o from-glb.exr >glb.json 2>>err.txt; then
  cmp -s from-obj.exr from-glb.exr && ok || bad "gf-gimage: the .glb's image differs from the .obj's"
  check glb.json 'd["seam_aligned"] is True and d["seam_segments_copied"] == d["seam_segments"] > 0'
else
  bad "gf-param/gf-gimage on the .glb: $(head -c 300 err.txt)"
fi

# Malformed files: "FILE | fragment" rows in tests/bad/gltf/expected.txt.
rows=0
while IFS='|' read -r file fragment; do
  [ -z "$file" ] || [ "${file:0:1}" = "#" ] && continue
  file=${file%% }
  fragment=${fragment# }
  rows=$((rows + 1))
  rc=0
  "$inspect" "$bad/$file" >out.txt 2>err.txt || rc=$?
  mapfile -t err <err.txt
  if [ $rc = 1 ] && [ ${#err[@]} = 1 ] && [[ ${err[0]} == "gf-inspect: $bad/$file: "* ]] &&
    [[ ${err[0]} == *"$fragment"* ]]; then
    ok
  else
    bad "$file: exit $rc, stderr: ${err[*]:0:3} (expected '$fragment')"
  fi
done <"$bad/expected.txt"
[ $rows -ge 10 ] && ok || bad "only $rows malformed cases listed"
for f in "$bad"/*.gltf "$bad"/*.glb; do
  grep -q "^${f##*/} " "$bad/expected.txt" || bad "${f##*/}: not listed in expected.txt"
done
cmd_end
