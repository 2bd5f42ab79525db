#!/bin/bash
# gf-field on a real geometry image (tests/data/closed-spot.obj through
# gf-param and gf-gimage): the build and its JSON, gf-inspect's summary,
# the same bytes for any thread count, tiles and --rows bands merged into the
# one-shot file, --brute-force equal to the BVH, bad input and bad usage with
# one-line errors and no output left behind, the memory limit, progress.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_field
rm -f ./*.exr ./*.json ./*.png ./*.txt
bin=$GF_BIN
need_tools gf-param gf-gimage gf-field gf-inspect
"$bin/gf-param" -q "$GF_TEST_DATA/closed-spot.obj" -o spot_uv.obj
"$bin/gf-gimage" -q --no-error --size 33 spot_uv.obj -o spot.exr

# The build: counts add up, the hit fraction is the measured one, the
# report's figures agree with each other.
"$bin/gf-field" spot.exr -o f.exr -n 6 --json >f.json 2>notes.txt && ok || bad "gf-field build"
python3 - f.json <<'PY' && ok || bad "gf-field --json"
import json, sys
d = json.load(open(sys.argv[1]))
S = 6 * 6 * 6
assert d["n"] == 6 and d["samples"] == S and d["rows"] == [0, S], d
assert d["entries"] == S * S
assert d["same_face"] == S * 36
assert d["traced"] + d["culled"] + d["same_face"] == d["entries"]
# Measured 22128 hits of 46656 (0.47428; release and sanitizer builds):
# within 0.5% of the entries. The hits equal the brute force's, bit for bit,
# below (--brute-force, the same bytes); test_field_brute checks the table
# entry by entry against an independent brute force.
assert abs(d["valid_fraction"] - 22128 / 46656) <= 0.005, d["valid_fraction"]
assert d["hits"] == round(d["valid_fraction"] * d["entries"])
# 32 x 32 quads, two triangles each, none degenerate on this surface.
assert d["triangles"] == 2048 and d["gimage_size"] == 33, d["triangles"]
assert d["table_bytes"] == d["entries"] * 8
assert d["method"] == "bvh" and d["threads"] >= 1
# Timings are not asserted, only the report's arithmetic: compute = BVH +
# trace, rays per second = traced / trace seconds.
for k in ("read_seconds", "bvh_seconds", "trace_seconds", "compute_seconds", "write_seconds"):
    assert d[k] > 0 and d[k] < 1e6, (k, d[k])
assert abs(d["compute_seconds"] - (d["bvh_seconds"] + d["trace_seconds"])) <= 1e-9 * d["compute_seconds"] + 1e-12, d
assert abs(d["rays_per_second"] * d["trace_seconds"] - d["traced"]) <= 1e-9 * d["traced"], d
PY
grep -q "needs .* MB" notes.txt && grep -q "segments traced" notes.txt && ok || bad "notes: $(cat notes.txt)"

# gf-inspect reads it back: the same n and hit fraction, coverage per face.
"$bin/gf-inspect" --json f.exr >inspect.json && ok || bad "gf-inspect --json"
python3 - f.json inspect.json <<'PY' && ok || bad "gf-inspect summary"
import json, sys
b, d = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert d["kind"] == "field" and d["n"] == 6 and d["complete"] is True
assert abs(d["valid_fraction"] - b["valid_fraction"]) < 1e-12
cov = d["coverage"]
assert sorted(cov) == sorted(["-X", "+X", "-Y", "+Y", "-Z", "+Z"])
# The mean per-face coverage of the traced pairs is the hit fraction scaled
# by the share of pairs on different faces (5/6).
mean = sum(cov.values()) / 6
assert abs(mean * 5 / 6 - d["valid_fraction"]) < 1e-9, (mean, d["valid_fraction"])
PY
"$bin/gf-inspect" f.exr >human.txt && grep -q "valid fraction" human.txt && ok || bad "human summary"
"$bin/gf-inspect" f.exr --png rows.png --rows 10:14 -q && [ -s rows.png ] && ok || bad "--png rows"
"$bin/gf-inspect" f.exr --png table.png -q && [ -s table.png ] && ok || bad "--png table"

# Any thread count, the same bytes.
"$bin/gf-field" -q spot.exr -o f1.exr -n 6 -j 1
"$bin/gf-field" -q spot.exr -o f3.exr -n 6 -j 3
cmp -s f.exr f1.exr && cmp -s f.exr f3.exr && ok || bad "thread counts give different files"

# Tiles and bands merge into the one-shot file, byte for byte.
for k in 1 2 3; do "$bin/gf-field" -q spot.exr -o "tile$k.exr" -n 6 --tile "$k/3"; done
"$bin/gf-field" -q --merge tile3.exr tile1.exr tile2.exr -o merged.exr
cmp -s f.exr merged.exr && ok || bad "--tile bands merged differ from the one-shot build"
"$bin/gf-field" -q spot.exr -o r1.exr -n 6 --rows 0:5
"$bin/gf-field" -q spot.exr -o r2.exr -n 6 --rows 5:216
"$bin/gf-field" -q --merge r2.exr r1.exr -o merged2.exr
cmp -s f.exr merged2.exr && ok || bad "--rows bands merged differ"
"$bin/gf-inspect" --json r1.exr | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["rows"]==[0,5] and d["complete"] is False' \
  && ok || bad "a band's rows"
for c in zip zips piz none; do
  "$bin/gf-field" -q spot.exr -o "c_$c.exr" -n 4 --compression "$c"
  "$bin/gf-field" -q spot.exr -o "c_${c}_a.exr" -n 4 --compression "$c" --rows 0:37
  "$bin/gf-field" -q spot.exr -o "c_${c}_b.exr" -n 4 --compression "$c" --rows 37:96
  "$bin/gf-field" -q --merge "c_${c}_b.exr" "c_${c}_a.exr" -o "c_${c}_m.exr" --compression "$c"
  cmp -s "c_$c.exr" "c_${c}_m.exr" && ok || bad "--compression $c: merge differs"
done
expect_msg 1 "no band" "$bin/gf-field" --merge r2.exr -o gap.exr
[ ! -e gap.exr ] && ok || bad "a failed merge left gap.exr"

# The reference: every segment against every triangle, bit for bit, and the
# same hit count in its report.
"$bin/gf-field" -q spot.exr -o bvh3.exr -n 3
"$bin/gf-field" -q spot.exr -o brute3.exr -n 3 --brute-force
cmp -s bvh3.exr brute3.exr && ok || bad "--brute-force differs from the BVH build"
"$bin/gf-field" spot.exr -o brute6.exr -n 6 --brute-force --json >brute6.json 2>/dev/null
cmp -s f.exr brute6.exr && ok || bad "--brute-force differs from the BVH build (n = 6)"
python3 - f.json brute6.json <<'PY' && ok || bad "--brute-force: another hit count"
import json, sys
b, r = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert r["method"] == "brute-force" and r["hits"] == b["hits"], (r["hits"], b["hits"])
assert r["culled"] == 0 and r["traced"] == b["traced"] + b["culled"]
PY

# Bad input: one line on stderr naming the file, exit 1, no output.
expect_msg 1 "^gf-field: $GF_TEST_DATA/closed-spot.obj: " "$bin/gf-field" "$GF_TEST_DATA/closed-spot.obj" -o x.exr
[ ! -e x.exr ] && ok || bad "output left after bad input"
expect_msg 1 "^gf-field: f.exr: " "$bin/gf-field" f.exr -o x.exr
expect_msg 1 "^gf-field: missing.exr: " "$bin/gf-field" missing.exr -o x.exr
head -c 2000 spot.exr >trunc.exr
expect_msg 1 "^gf-field: trunc.exr: " "$bin/gf-field" trunc.exr -o x.exr
[ ! -e x.exr ] && ok || bad "output left after a truncated input"
[ "$(wc -l <err.txt)" = 1 ] && ok || bad "error is not one line: $(cat err.txt)"

# Bad usage: exit 2, the bound named.
expect_msg 2 "\[2, 128\]" "$bin/gf-field" spot.exr -o x.exr --n 1
expect_msg 2 "\[2, 128\]" "$bin/gf-field" spot.exr -o x.exr --n 129
expect_msg 2 "past the 216 rows" "$bin/gf-field" spot.exr -o x.exr -n 6 --rows 0:300
expect_msg 2 "empty" "$bin/gf-field" spot.exr -o x.exr --rows 9:3
expect_msg 2 "tile" "$bin/gf-field" spot.exr -o x.exr --tile 0/3
expect_msg 2 "tile" "$bin/gf-field" spot.exr -o x.exr --tile 4/3
expect_msg 2 "exclude" "$bin/gf-field" spot.exr -o x.exr --tile 1/3 --rows 0:4
expect_msg 2 "no output" "$bin/gf-field" spot.exr
expect_msg 2 "compression" "$bin/gf-field" spot.exr -o x.exr --compression b44
[ ! -e x.exr ] && ok || bad "output left after bad usage"

# Memory: announced, refused above the limit, pointing to bands.
expect_msg 1 "above the limit.*--rows" "$bin/gf-field" spot.exr -o big.exr -n 64 --max-memory 100
grep -q "needs 48" err.txt && ok || bad "the need was not announced: $(cat err.txt)"
[ ! -e big.exr ] && ok || bad "output left after refusing"

# Progress only when asked (stderr is not a terminal here); -q is silent.
"$bin/gf-field" spot.exr -o p.exr -n 6 --progress 2>progress.txt
grep -q "tracing" progress.txt && ok || bad "--progress shows no progress"
"$bin/gf-field" spot.exr -o p.exr -n 6 2>noprogress.txt
! grep -q "tracing" noprogress.txt && ok || bad "progress shown on a non-terminal"
"$bin/gf-field" -q spot.exr -o p.exr -n 6 2>quiet.txt
[ ! -s quiet.txt ] && ok || bad "-q printed: $(cat quiet.txt)"

# Standard output.
"$bin/gf-field" -q spot.exr -o - -n 6 >stdout.exr
cmp -s f.exr stdout.exr && ok || bad "-o - differs from the file"

cmd_end
