#!/bin/bash
# gf-pack and gf-inspect on .gfp files: a small height field through
# gf-gimage and gf-field, packed quantized and lossless; summaries, the
# --trace mode, determinism across -j, bands, and bad input that must fail
# cleanly, leaving no output file.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_pack
rm -f ./*.gfp ./*.exr ./*.obj
bin=$GF_BIN
need_tools gf-gimage gf-field gf-pack gf-inspect

# A parameterized height field (uv = xy), and a second one with other heights.
python3 - <<'PY'
import math
for name, amp in (("hill", 0.3), ("other", 0.2)):
    k = 9
    with open(name + ".obj", "w") as f:
        for j in range(k):
            for i in range(k):
                x, y = i / (k - 1), j / (k - 1)
                f.write("v %.6f %.6f %.6f\n" % (x, y, amp * math.sin(3 * x) * math.cos(2 * y)))
        for j in range(k):
            for i in range(k):
                f.write("vt %.6f %.6f\n" % (i / (k - 1), j / (k - 1)))
        for j in range(k - 1):
            for i in range(k - 1):
                a = j * k + i + 1
                b, c, d = a + 1, a + k + 1, a + k
                f.write("f %d/%d %d/%d %d/%d\n" % (a, a, b, b, c, c))
                f.write("f %d/%d %d/%d %d/%d\n" % (a, a, c, c, d, d))
PY
expect 0 "$bin/gf-gimage" -q --no-error --size 17 hill.obj -o hill.exr
expect 0 "$bin/gf-gimage" -q --no-error --size 17 other.obj -o other.exr
expect 0 "$bin/gf-field" -q --n 4 hill.exr -o hill.field.exr

# Quantized, with the report.
expect 0 "$bin/gf-pack" --json hill.exr hill.field.exr -o hill.gfp
[ -s hill.gfp ] && ok || bad "no hill.gfp"
python3 - out.txt hill.gfp <<'PY' && ok || bad "gf-pack --json report"
import json, os, sys
r = json.load(open(sys.argv[1]))
assert r["n"] == 4 and r["gimage_size"] == 17, r
assert r["bytes"] == os.path.getsize(sys.argv[2]), r
assert not r["lossless"]
assert 0 < r["uv_error"] <= 0.5 / 65534 + 1.2e-7, r["uv_error"]
assert r["uv_position_error"] <= r["uv_position_bound"] < 1e-4, r
assert r["position_error"] <= r["position_bound"] < 1e-5, r
assert r["normal_error_deg"] <= 0.01, r
assert r["uv_position_error"] < r["lookup_cell"] / 100, r
kinds = [s["kind"] for s in r["sections"]]
# sparse by default (formats/gfp.md 1.2): the index and tiles last, by kind
assert kinds[0] == "positions" and kinds[-2:] == ["field_index", "field_tiles"], kinds
assert r["has_field"] and r["tiles"] == 12 * 12 and 0 < r["tiles_stored"] < r["tiles"], r
PY

# gf-inspect summarizes and validates it.
expect 0 "$bin/gf-inspect" --json hill.gfp
python3 - out.txt hill.gfp <<'PY' && ok || bad "gf-inspect --json on a .gfp"
import json, os, sys
r = json.load(open(sys.argv[1]))
assert r["kind"] == "gfp" and r["n"] == 4 and r["gimage_size"] == 17, r
assert r["bytes"] == os.path.getsize(sys.argv[2]), r
assert r["quantized"] is True
s = r["sections"]
t = [x for x in s if x["kind"] == "field_tiles"][0]
assert t["width"] == 64 and t["encoding"] == "uv16" and t["height"] == r["tiles_stored"], s
assert [x for x in s if x["kind"] == "field_index"][0]["width"] == 12, s
assert r["sparse"] and r["has_field"] and 0 < r["valid_fraction"] < 1, r
PY
expect 0 "$bin/gf-inspect" hill.gfp
grep -q "field n = 4" out.txt && grep -q "checksums verified" out.txt && ok || bad "human summary: $(cat out.txt)"

# Lossless is larger and float32; the same for any -j.
expect 0 "$bin/gf-pack" -q --lossless -j 1 hill.exr hill.field.exr -o l1.gfp
expect 0 "$bin/gf-pack" -q --lossless -j 2 hill.exr hill.field.exr -o l2.gfp
cmp -s l1.gfp l2.gfp && ok || bad "lossless output differs between -j 1 and -j 2"
expect 0 "$bin/gf-pack" -q -j 1 hill.exr hill.field.exr -o q1.gfp
cmp -s q1.gfp hill.gfp && ok || bad "quantized output differs between -j 1 and the default"
[ "$(stat -c %s l1.gfp)" -gt "$(stat -c %s hill.gfp)" ] && ok || bad "lossless is not larger"
expect 0 "$bin/gf-inspect" --json l1.gfp
grep -q '"quantized":false' out.txt && ok || bad "lossless file reported quantized"
expect 0 "$bin/gf-pack" -q --level 0 --no-normals --no-colors hill.exr hill.field.exr -o bare.gfp
expect 0 "$bin/gf-inspect" --json bare.gfp
python3 -c '
import json; r = json.load(open("out.txt"))
assert [s["kind"] for s in r["sections"]] in (["positions", "field_index", "field_tiles"], ["positions", "origin", "field_index", "field_tiles"]), r
assert all(s["compression"] == "stored" for s in r["sections"]), r
' && ok || bad "--no-normals --no-colors --level 0"
"$bin/gf-pack" -q hill.exr hill.field.exr -o - >stdout.gfp && cmp -s stdout.gfp hill.gfp && ok || bad "-o - differs"

# The dense table (--dense) holds the same entries: the same traces; without
# a field (no field input) the image alone, n = 0, drawn and never looked up.
expect 0 "$bin/gf-pack" -q --dense hill.exr hill.field.exr -o dense.gfp
expect 0 "$bin/gf-inspect" --json dense.gfp
python3 -c '
import json; r = json.load(open("out.txt"))
assert r["sections"][0]["kind"] == "field_uv" and r["sections"][0]["width"] == 96 and not r["sparse"], r
' && ok || bad "--dense"
[ "$(stat -c %s dense.gfp)" -gt "$(stat -c %s hill.gfp)" ] && ok || bad "the dense file is not larger"
expect 0 "$bin/gf-pack" --json hill.exr -o bare-image.gfp
python3 -c '
import json; r = json.load(open("out.txt"))
assert r["n"] == 0 and not r["has_field"] and r["field_hits"] == 0 and r["tiles"] == 0, r
kinds = [s["kind"] for s in r["sections"]]
assert kinds[0] == "positions" and not {"field_uv", "field_index", "field_tiles"} & set(kinds), r
' && ok || bad "gf-pack without a field"
expect 0 "$bin/gf-inspect" bare-image.gfp
grep -q "no field" out.txt && ok || bad "gf-inspect: $(cat out.txt)"
expect 1 "$bin/gf-inspect" bare-image.gfp --trace </dev/null
grep -q "^gf-inspect: bare-image.gfp: the object has no field" err.txt && [ "$(wc -l <err.txt)" = 1 ] &&
  ok || bad "--trace without a field: $(cat err.txt)"

# --trace: one output line per ray, in order; the lookup modes.
cat >rays.txt <<'EOF'
0.5 0.5 5 0 0 -1
0.25 0.75 -5 0 0 1
9 9 9 1 0 0
0.3 0.6 0.2 0 0 -1
EOF
for mode in nearest linear refine; do
  "$bin/gf-inspect" hill.gfp --trace --lookup $mode <rays.txt >trace.txt 2>err.txt && ok || bad "--trace --lookup $mode"
  [ "$(wc -l <trace.txt)" = 4 ] && ok || bad "$mode: $(cat trace.txt)"
  [ "$(sed -n 3p trace.txt)" = miss ] && ok || bad "$mode: a ray away from the box hits"
  python3 - trace.txt $mode <<'PY' && ok || bad "$mode: hits $(cat trace.txt)"
import math, sys
lines = open(sys.argv[1]).read().split("\n")
mode = sys.argv[2]
k = 9
Z = [[float("%.6f" % (0.3 * math.sin(3 * i / (k - 1)) * math.cos(2 * j / (k - 1))))
      for i in range(k)] for j in range(k)]
def z(x, y):  # the mesh itself: the image's triangles subdivide its triangles
    i, j = min(int(x * (k - 1)), k - 2), min(int(y * (k - 1)), k - 2)
    fx, fy = x * (k - 1) - i, y * (k - 1) - j
    z00, z10, z01, z11 = Z[j][i], Z[j][i + 1], Z[j + 1][i], Z[j + 1][i + 1]
    if fx >= fy:
        return z00 + fx * (z10 - z00) + fy * (z11 - z10)
    return z00 + fx * (z11 - z01) + fy * (z01 - z00)
# Tolerances a few times what was measured (n = 4, N = 17, heights in
# [-0.3, 0.13]; rays at (0.5, 0.5) and (0.25, 0.75)):
# - height at the ray: nearest 0.073, 0.069; linear 0.0089, 0.0042; refine < 1e-7;
# - distance in xy from the ray: nearest 0.180, 0.173; linear 0.0052, 0.0053;
# - the nearest hit is a point of the surface: |z - z(x, y)| 2.4e-6, 1.3e-6
#   (linear blends points of 16 chords, so it is not).
# A flat answer (z = 0) fails every mode: the height at the first ray is 0.16.
tol, xy_tol = {"nearest": (0.15, 0.4), "linear": (0.03, 0.02), "refine": (1e-5, 1e-9)}[mode]
for line, (rx, ry), sign in ((lines[0], (0.5, 0.5), -1), (lines[1], (0.25, 0.75), 1)):
    t, x, y, zz = map(float, line.split())
    assert abs(zz - z(rx, ry)) < tol and abs(t - (5 + sign * zz)) < 1e-6, line
    assert math.hypot(x - rx, y - ry) < xy_tol, line
    if mode != "linear":
        assert abs(zz - z(x, y)) < 2e-5, line
if mode == "refine":
    # From inside the box, above the surface, downwards.
    t, x, y, zz = map(float, lines[3].split())
    assert abs(zz - z(0.3, 0.6)) < tol and abs(t - (0.2 - zz)) < 1e-6 and abs(x - 0.3) < 1e-9, lines[3]
PY
done
"$bin/gf-inspect" hill.gfp --trace --json <rays.txt >trace.json && ok || bad "--trace --json"
python3 -c '
import json; r = [json.loads(l) for l in open("trace.json")]
assert len(r) == 4 and r[0]["hit"] and not r[2]["hit"] and len(r[0]["normal"]) == 3, r
' && ok || bad "--trace --json lines"
expect 2 "$bin/gf-inspect" hill.gfp --trace --lookup cubic
grep -q "unknown mode" err.txt && ok || bad "bad --lookup message"
printf '0 0 0 1 1\n' >badray.txt
expect 1 "$bin/gf-inspect" hill.gfp --trace <badray.txt
grep -q "line 1: expected a ray" err.txt && ok || bad "bad ray line message: $(cat err.txt)"

# Bands of the field join into the same file.
if "$bin/gf-field" --help | grep -q -- "--rows"; then
  expect 0 "$bin/gf-field" -q --n 4 --rows 0:40 hill.exr -o band1.exr
  expect 0 "$bin/gf-field" -q --n 4 --rows 40:96 hill.exr -o band2.exr
  expect 0 "$bin/gf-pack" -q hill.exr band2.exr band1.exr -o bands.gfp
  cmp -s bands.gfp hill.gfp && ok || bad "bands give another file"
  expect 1 "$bin/gf-pack" -q hill.exr band1.exr -o part.gfp
  grep -q "do not cover" err.txt && ok || bad "missing band message: $(cat err.txt)"
  [ ! -e part.gfp ] && ok || bad "part.gfp left behind"
fi

for mode in nearest linear refine; do
  "$bin/gf-inspect" hill.gfp --trace --lookup $mode <rays.txt >sparse.txt 2>&1
  "$bin/gf-inspect" dense.gfp --trace --lookup $mode <rays.txt >dense.txt 2>&1
  cmp -s sparse.txt dense.txt && ok || bad "$mode: the sparse and dense files trace differently"
done

# Bad input: clear errors, exit 1, no output file.
expect 1 "$bin/gf-pack" -q other.exr hill.field.exr -o mismatch.gfp
grep -q "another geometry image" err.txt && ok || bad "mismatch message: $(cat err.txt)"
[ ! -e mismatch.gfp ] && ok || bad "mismatch.gfp left behind"
expect 1 "$bin/gf-pack" -q hill.exr hill.exr -o wrong.gfp
[ ! -e wrong.gfp ] && ok || bad "wrong.gfp left behind"
expect 1 "$bin/gf-pack" -q nosuch.exr hill.field.exr -o x.gfp
grep -q "^gf-pack: nosuch.exr" err.txt && ok || bad "missing input message: $(cat err.txt)"
expect 2 "$bin/gf-pack" -o x.gfp
expect 2 "$bin/gf-pack" hill.exr hill.field.exr
expect 2 "$bin/gf-pack" --json hill.exr hill.field.exr -o -
expect 2 "$bin/gf-pack" --level 25 hill.exr hill.field.exr -o x.gfp
[ ! -e x.gfp ] && ok || bad "x.gfp left behind"

# Corrupt files: truncated, flipped, another version.
size=$(stat -c %s hill.gfp)
head -c $((size - 7)) hill.gfp >trunc.gfp
expect 1 "$bin/gf-inspect" trunc.gfp
grep -q "^gf-inspect: trunc.gfp: truncated" err.txt && ok || bad "truncated message: $(cat err.txt)"
head -c 100 hill.gfp >short.gfp
expect 1 "$bin/gf-inspect" short.gfp
grep -q "truncated" err.txt && ok || bad "short message: $(cat err.txt)"
python3 - <<'PY'
d = bytearray(open("hill.gfp", "rb").read())
d[len(d) - 5] ^= 0x10
open("flip.gfp", "wb").write(d)
d = bytearray(open("hill.gfp", "rb").read())
d[4] = 9
open("v9.gfp", "wb").write(d)
PY
expect 1 "$bin/gf-inspect" flip.gfp
grep -q "checksum" err.txt && ok || bad "flip message: $(cat err.txt)"
expect 1 "$bin/gf-inspect" v9.gfp
grep -q "version 9" err.txt && ok || bad "version message: $(cat err.txt)"
expect 1 "$bin/gf-inspect" flip.gfp --trace </dev/null

cmd_end
