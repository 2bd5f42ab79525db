#!/bin/bash
# gf-gimage and gf-inspect on geometry images: the output is a valid,
# deterministic OpenEXR file that other OpenEXR tools read, the image of a
# closed mesh is watertight, --json and --target-error report what they
# should, and bad input or usage fails cleanly without leaving a file.
set -eu
mkdir -p "$GF_SCRATCH"
cd "$GF_SCRATCH"
rm -f ./*.exr ./*.png ./*.json ./*.obj ./*.txt
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
G="$GF_BIN/gf-gimage"
I="$GF_BIN/gf-inspect"

# expect RC CMD...: runs CMD, stderr to err.txt, stdout to out.txt
expect() {
  local want=$1
  shift
  set +e
  "$@" >out.txt 2>err.txt
  local rc=$?
  set -e
  if [ "$rc" = "$want" ]; then ok; else bad "exit $rc (want $want): $*: $(head -c 300 err.txt)"; fi
}
has() { if grep -q -- "$1" "$2"; then ok; else bad "$2 lacks '$1': $(head -c 300 "$2")"; fi; }
json() { python3 -c "import json,sys; d=json.load(open('$1')); print($2)"; }

# A torus with uv on an m x m grid whose opposite sides are glued (the seam
# vertices duplicated, their positions printed from the same integers, so
# bitwise equal), and a flat disk.
torus() {
  awk -v m="$1" 'BEGIN {
    pi = atan2(0, -1)
    for (j = 0; j <= m; j++) for (i = 0; i <= m; i++) {
      a = 2 * pi * (i % m) / m; b = 2 * pi * (j % m) / m
      printf "v %.9g %.9g %.9g\n", (1 + 0.35 * cos(b)) * cos(a), (1 + 0.35 * cos(b)) * sin(a), 0.35 * sin(b)
    }
    for (j = 0; j <= m; j++) for (i = 0; i <= m; i++) printf "vt %.17g %.17g\n", i / m, j / m
    for (j = 0; j < m; j++) for (i = 0; i < m; i++) {
      p = j * (m + 1) + i + 1; q = p + 1; r = p + m + 2; s = p + m + 1
      printf "f %d/%d %d/%d %d/%d\nf %d/%d %d/%d %d/%d\n", p, p, q, q, r, r, p, p, r, r, s, s
    }
  }'
}
disk() {
  awk -v m="$1" -v flip="${2:-0}" -v out="${3:-0}" 'BEGIN {
    for (j = 0; j <= m; j++) for (i = 0; i <= m; i++) printf "v %.9g %.9g %.9g\n", i / m, j / m, 0.1 * (i % 2)
    for (j = 0; j <= m; j++) for (i = 0; i <= m; i++) {
      u = i / m; if (out && i == 1 && j == 1) u = 1.5
      printf "vt %.17g %.17g\n", u, j / m
    }
    for (j = 0; j < m; j++) for (i = 0; i < m; i++) {
      p = j * (m + 1) + i + 1; q = p + 1; r = p + m + 2; s = p + m + 1
      if (flip && i == 2 && j == 2) { t = q; q = r; r = t }
      printf "f %d/%d %d/%d %d/%d\nf %d/%d %d/%d %d/%d\n", p, p, q, q, r, r, p, p, r, r, s, s
    }
  }'
}
torus 24 >torus.obj
disk 6 >disk.obj
disk 6 1 >flipped.obj
disk 6 0 1 >outside.obj

# ---- the default run ------------------------------------------------------
expect 0 "$G" torus.obj -o torus.exr --json
cp out.txt run.json
has '"hausdorff"' run.json
[ -s torus.exr ] && ok || bad "no torus.exr"
[ "$(json run.json 'd["size"]')" = 257 ] && ok || bad "default size"
[ "$(json run.json 'd["seam_aligned"]')" = True ] && ok || bad "seam not aligned"
[ "$(json run.json 'd["seam_step"]')" = 1 ] && ok || bad "seam step"
[ "$(json run.json 'int(0 < d["rms"] <= d["hausdorff"] < 0.01)')" = 1 ] && ok || bad "errors out of range"
[ "$(json run.json 'int(abs(d["psnr"] + 20 * __import__("math").log10(d["rms"])) < 1e-9)')" = 1 ] && ok || bad "psnr"
for k in seconds normal_error_deg snapped_pixels; do has "\"$k\"" run.json; done
# a human line on stderr, nothing with -q
expect 0 "$G" --size 33 torus.obj -o torus2.exr
has "hausdorff" err.txt
expect 0 "$G" -q --size 33 torus.obj -o torus2.exr
[ ! -s err.txt ] && ok || bad "-q printed: $(cat err.txt)"

# ---- deterministic bytes, any thread count; -o - ---------------------------
expect 0 "$G" -q -j 1 --size 65 torus.obj -o j1.exr
expect 0 "$G" -q -j 2 --size 65 --no-error torus.obj -o j2.exr
cmp -s j1.exr j2.exr && ok || bad "-j 1 and -j 2 differ"
set +e
"$G" -q --size 65 --no-error torus.obj -o - >stdout.exr 2>err.txt
rc=$?
set -e
[ $rc = 0 ] && cmp -s stdout.exr j1.exr && ok || bad "-o - differs"

# ---- other OpenEXR tools read it ----------------------------------------------
if command -v exrheader >/dev/null 2>&1; then
  expect 0 exrheader torus.exr
  has "P.X" out.txt
  has "gfGimageVersion" out.txt
  has "gfBoundsMin" out.txt
else
  echo "exrheader not installed: skipped"
fi

# ---- gf-inspect: summary, validation, pictures ---------------------------------
expect 0 "$I" --json torus.exr
cp out.txt insp.json
[ "$(json insp.json 'd["kind"]')" = gimage ] && ok || bad "kind"
[ "$(json insp.json 'd["watertight"]')" = True ] && ok || bad "torus image not watertight: $(cat insp.json)"
[ "$(json insp.json 'd["valid"]')" = True ] && ok || bad "not valid: $(cat insp.json)"
[ "$(json insp.json 'd["size"]')" = 257 ] && ok || bad "inspect size"
[ "$(json insp.json 'len(d["channels"])')" = 6 ] && ok || bad "channels"
expect 0 "$I" torus.exr
has "watertight    yes" out.txt
for ch in P N P.Z N.X; do
  expect 0 "$I" --png "pic-$ch.png" --channel "$ch" torus.exr
  [ "$(head -c 4 "pic-$ch.png" | od -An -c | tr -d ' ')" = "211PNG" ] && ok || bad "--png $ch is no PNG"
done
expect 1 "$I" --png nope.png --channel R torus.exr
has "no R channel" err.txt
[ ! -e nope.png ] && ok || bad "nope.png left behind"
expect 1 "$I" --png nope.png --channel Q torus.exr
head -c 2000 torus.exr >trunc.exr
expect 1 "$I" trunc.exr
has "trunc.exr" err.txt

# ---- a disk: open border; a texture looked up through the mesh's own uv -----
expect 0 "$G" disk.obj -o disk.exr --size 13 --json
[ "$(json out.txt 'd["open_boundary_edges"]')" = 24 ] && ok || bad "disk boundary"
expect 0 "$I" --json disk.exr
[ "$(json out.txt 'd["boundary_edges"]')" = 48 ] && ok || bad "disk image border"
expect 0 "$G" torus.obj -o tex.exr --size 33 --texture pic-P.png --texture-mesh torus.obj
expect 0 "$I" --json tex.exr
[ "$(json out.txt 'd["has_colors"]')" = True ] && ok || bad "texture gave no colors"

# ---- --target-error -----------------------------------------------------------
expect 0 "$G" torus.obj -o target.exr --target-error 0.004 --json
cp out.txt target.json
[ "$(json target.json 'int(d["hausdorff"] <= 0.004)')" = 1 ] && ok || bad "target not met"
[ "$(json target.json 'int(all(t["hausdorff"] > 0.004 for t in d["tried"] if t["size"] < d["size"]))')" = 1 ] && ok || bad "a smaller size met the target: $(cat target.json)"
expect 0 "$G" torus.obj -o target.exr --target-error 0.01 --metric rms --json
[ "$(json out.txt 'int(d["rms"] <= 0.01 and d["metric"] == "rms")')" = 1 ] && ok || bad "rms target"
expect 1 "$G" torus.obj -o never.exr --target-error 1e-9 --max-size 40
has "no size up to" err.txt
[ ! -e never.exr ] && ok || bad "never.exr left behind"

# ---- bad input: a clear error, no output file ----------------------------------
expect 1 "$G" "$GF_TEST_DATA/closed-spot.obj" -o nouv.exr
has "no uv" err.txt
expect 1 "$G" flipped.obj -o flipped.exr
has "flipped uv triangles" err.txt
expect 1 "$G" outside.obj -o outside.exr
has "outside the unit square" err.txt
expect 1 "$G" no-such.obj -o x.exr
has "gf-gimage: " err.txt
for f in nouv flipped outside x; do [ ! -e "$f.exr" ] && ok || bad "$f.exr left behind"; done
ls -a | grep -q '\.tmp\.' && bad "temporary file left behind" || ok

# ---- bad usage: exit 2 ----------------------------------------------------------
expect 2 "$G" torus.obj
expect 2 "$G" torus.obj -o x.exr --size 1
expect 2 "$G" torus.obj -o x.exr --size 9000
expect 2 "$G" torus.obj -o x.exr --size abc
expect 2 "$G" torus.obj -o x.exr --compression lzw
expect 2 "$G" torus.obj -o - --json
expect 2 "$G" torus.obj -o x.exr --size 33 --target-error 0.01
expect 2 "$G" torus.obj -o x.exr --texture pic-P.png
expect 2 "$G" torus.obj disk.obj -o x.exr
[ ! -e x.exr ] && ok || bad "x.exr left behind"

# ---- every compression round-trips to the same pixels ------------------------------
for c in none zips piz rle; do
  expect 0 "$G" -q --no-error torus.obj -o "c-$c.exr" --compression "$c" --size 65
  expect 0 "$I" --json "c-$c.exr"
  [ "$(json out.txt 'd["compression"]')" = "$c" ] && ok || bad "compression $c"
done

# ---- real meshes through gf-param, when this build has it: closed ones must
# come out watertight (welded by position, every edge has two triangles) ----
if [ -x "$GF_BIN/gf-param" ]; then
  for m in closed-spot genus-bob; do
    expect 0 "$GF_BIN/gf-param" -q "$GF_TEST_DATA/$m.obj" -o "$m.uv.obj"
    expect 0 "$G" -q --size 65 "$m.uv.obj" -o "$m.exr" --json
    [ "$(json out.txt 'd["seam_aligned"]')" = True ] && ok || bad "$m: seam not aligned"
    expect 0 "$I" --json "$m.exr"
    [ "$(json out.txt 'int(d["watertight"] and d["boundary_edges"] == 0 and d["nonmanifold_edges"] == 0)')" = 1 ] &&
      ok || bad "$m image not watertight: $(cat out.txt)"
  done
else
  echo "no gf-param in $GF_BIN: the real-mesh checks are skipped"
fi

echo "cmd_gimage: $pass passed, $fail failed"
[ $fail = 0 ]
