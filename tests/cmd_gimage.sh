#!/bin/bash
# gf-gimage and gf-inspect on geometry images: the output is a valid,
# deterministic OpenEXR file that other OpenEXR tools read, the image of a
# closed mesh is watertight, --json and --target-error report what they
# should, and bad input or usage fails cleanly without leaving a file.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_gimage
rm -f ./*.exr ./*.png ./*.json ./*.obj ./*.txt
G="$GF_BIN/gf-gimage"
I="$GF_BIN/gf-inspect"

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
check run.json 'd["size"] == 257' 'd["seam_aligned"] is True' 'd["seam_step"] == 1' \
  '0 < d["rms"] <= d["hausdorff"] < 0.01' 'abs(d["psnr"] + 20 * math.log10(d["rms"])) < 1e-9' \
  'list(d)[:2] == ["input", "output"] and d["input"] == "torus.obj" and d["output"] == "torus.exr"' \
  'all(k in d for k in ("seconds", "normal_error_deg", "snapped_pixels", "error_samples"))' \
  '"target_error" not in d and "tried" not in d'
expect 0 "$G" --size 33 --no-error --json torus.obj -o torus2.exr
check out.txt '"hausdorff" not in d and "seam_step" in d and d["size"] == 33'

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
if have exrheader "reading the EXR with OpenEXR's exrheader"; then
  expect 0 exrheader torus.exr
  has "P.X" out.txt
  has "gfGimageVersion" out.txt
  has "gfBoundsMin" out.txt
fi

# ---- gf-inspect: summary, validation, pictures ---------------------------------
expect 0 "$I" --json torus.exr
cp out.txt insp.json
check insp.json 'd["kind"] == "gimage"' 'd["watertight"] is True' 'd["valid"] is True' \
  'd["size"] == 257' 'len(d["channels"]) == 6'
expect 0 "$I" torus.exr
has "watertight    yes" out.txt
for ch in P N P.Z N.X; do
  expect 0 "$I" --png "pic-$ch.png" --channel "$ch" torus.exr
  [ "$(head -c 4 "pic-$ch.png" | od -An -c | tr -d ' ')" = "211PNG" ] && ok || bad "--png $ch is no PNG"
done
expect 1 "$I" --png nope.png --channel R torus.exr
has "no R channel" err.txt
[ ! -e nope.png ] && ok || bad "nope.png left behind"
expect 2 "$I" --png nope.png --channel Q torus.exr  # a bad option value: usage
head -c 2000 torus.exr >trunc.exr
expect 1 "$I" trunc.exr
has "trunc.exr" err.txt

# ---- a disk: open border; a texture looked up through the mesh's own uv -----
expect 0 "$G" disk.obj -o disk.exr --size 13 --json
check out.txt 'd["open_boundary_edges"] == 24'
expect 0 "$G" torus.obj -o tex.exr --size 33 --texture pic-P.png --texture-mesh torus.obj
expect 0 "$I" --json disk.exr tex.exr
check out.txt 'd[0]["boundary_edges"] == 48' 'd[1]["has_colors"] is True'

# ---- --target-error -----------------------------------------------------------
expect 0 "$G" torus.obj -o target.exr --target-error 0.004 --json
cp out.txt target.json
check target.json 'd["hausdorff"] <= 0.004' 'd["target_error"] == 0.004 and d["metric"] == "hausdorff"' \
  'all(t["hausdorff"] > 0.004 for t in d["tried"] if t["size"] < d["size"])' \
  'list(d["tried"][0]) == ["size", "hausdorff", "rms"]'
expect 0 "$G" torus.obj -o target.exr --target-error 0.01 --metric rms --json
check out.txt 'd["rms"] <= 0.01 and d["metric"] == "rms"'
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
done
expect 0 "$I" --json c-none.exr c-zips.exr c-piz.exr c-rle.exr
check out.txt '[x["compression"] for x in d] == ["none", "zips", "piz", "rle"]' \
  'len(set(json.dumps([x[k] for k in ("bbox_min", "bbox_max", "welded_vertices", "edges")]) for x in d)) == 1'

# ---- real meshes through gf-param, when this build has it: closed ones must
# come out watertight (welded by position, every edge has two triangles) ----
if [ -x "$GF_BIN/gf-param" ]; then
  # The two parameterizations at once.
  "$GF_BIN/gf-param" -q "$GF_TEST_DATA/closed-spot.obj" -o closed-spot.uv.obj 2>param-spot.txt &
  spot=$!
  expect 0 "$GF_BIN/gf-param" -q "$GF_TEST_DATA/genus-bob.obj" -o genus-bob.uv.obj
  wait "$spot" && ok || bad "gf-param closed-spot: $(head -c 300 param-spot.txt)"
  for m in closed-spot genus-bob; do
    expect 0 "$G" -q --size 65 "$m.uv.obj" -o "$m.exr" --json
    cp out.txt "$m.json"
  done
  check closed-spot.json 'd["seam_aligned"] is True' \
    'json.load(open("genus-bob.json"))["seam_aligned"] is True'
  expect 0 "$I" --json closed-spot.exr genus-bob.exr
  check out.txt 'all(x["watertight"] and x["boundary_edges"] == 0 and x["nonmanifold_edges"] == 0 for x in d)' \
    'len(d) == 2'
else
  skip_part "gf-param is not built in $GF_BIN: the real-mesh checks skipped"
fi

cmd_end
