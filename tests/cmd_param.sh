#!/bin/bash
# gf-param: OBJ and PLY out, --json keys and values, determinism, the
# largest-component option, and bad input or usage failing cleanly with the
# documented exit status and no output file left behind.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_param
rm -f ./*.obj ./*.ply ./*.json ./*.txt
P="$GF_BIN/gf-param"
I="$GF_BIN/gf-inspect"
D="$GF_TEST_DATA"

# A closed genus-1 mesh: OBJ out, JSON report.
expect 0 "$P" "$D/genus-bob.obj" -o bob.obj --json --augment 0 --iterations 3
cp out.txt bob.json
check bob.json "d['genus'] == 1 and d['boundary_loops'] == 0 and d['faces'] == 10688" \
  "d['flipped_triangles'] == 0 and d['degenerate_triangles'] == 0" \
  "d['method'] == 'stretch' and d['fallback'] is False" \
  "1 <= d['qc_mean'] <= d['qc_max'] and d['stretch_l2'] >= 1" \
  "d['cut_edges'] > 0 and d['cut_length'] > 0 and d['seam_pairs'] >= 2" \
  "d['seconds'] > 0 and set(d['seconds_steps']) == {'prepare','cut','layout','solve','check'}" \
  "d['output_vertices'] > d['vertices'] and d['output_faces'] >= d['faces']" \
  "list(d)[:2] == ['input', 'output'] and d['threads'] >= 1 and d['read_seconds'] >= 0"
has "vt " bob.obj
[ -s bob.obj ] && ok || bad "bob.obj is empty"
# The output is one disk with uv, no flips (gf-inspect reads it back).
expect 0 "$I" --json bob.obj
cp out.txt inspect.json
check inspect.json "d['has_uv'] and d['flipped_triangles'] == 0 and d['uv_outside_unit_square'] == 0" \
  "d['boundary_loops'] == 1 and d['components'] == 1 and d['euler'] == 1"

# Deterministic: the same bytes for any thread count (the two runs at once).
"$P" "$D/genus-bob.obj" -o bob2.obj -q -j 1 --augment 0 --iterations 3 >/dev/null 2>err-j1.txt &
j1=$!
expect 0 "$P" "$D/genus-bob.obj" -o bob3.obj -q -j 2 --augment 0 --iterations 3
[ ! -s err.txt ] && ok || bad "-q printed: $(cat err.txt)"
wait "$j1" && ok || bad "-j 1: $(head -c 300 err-j1.txt)"
cmp -s bob.obj bob2.obj && ok || bad "-j 1 differs from the default"
cmp -s bob.obj bob3.obj && ok || bad "-j 2 differs from the default"

# A disk to PLY (ASCII and binary), a human line on stderr; methods.
expect 0 "$P" "$D/holes-face-mask.off" -o mask.ply -m conformal --augment 0
has "holes-face-mask.off\|mask.ply" err.txt
has "conformal\|mean-value\|stretch" err.txt
head -c 3 mask.ply | grep -q ply && ok || bad "mask.ply is not PLY"
expect 0 "$P" "$D/holes-face-mask.off" -o maskb.ply --binary -q -m mean-value --augment 0
grep -a -q "binary_little_endian" maskb.ply && ok || bad "maskb.ply is not binary"
for m in tutte lscm; do
  expect 0 "$P" "$D/holes-face-mask.off" -o "mask-$m.obj" -q -m "$m" --json --augment 0
  cp out.txt "mask-$m.json"
done
check mask-tutte.json "d['flipped_triangles'] == 0 and d['boundary_loops'] == 7"
check mask-lscm.json "d['flipped_triangles'] == 0 and d['boundary_loops'] == 7"
# Standard output: the same bytes as the file.
expect 0 "$P" "$D/holes-face-mask.off" -o - -q -m tutte --augment 0
has "^vt " out.txt
cmp -s out.txt mask-tutte.obj && ok || bad "-o - differs from the file"

# Fixed corners on a disk: a 12 x 12 grid of integer positions (exact in
# any format), corners given counter-clockwise from (12, 0); that first one
# lands on uv (0, 0).
awk 'BEGIN { k = 13
  for (j = 0; j < k; j++) for (i = 0; i < k; i++) printf "v %d %d %d\n", i, j, (i * j) % 3
  for (j = 0; j < k - 1; j++) for (i = 0; i < k - 1; i++) {
    a = j * k + i + 1; printf "f %d %d %d\nf %d %d %d\n", a, a + 1, a + k + 1, a, a + k + 1, a + k } }' >grid.obj
expect 0 "$P" grid.obj -o grid-uv.obj -q --iterations 1 --augment 0 --corner-vertices 12,168,156,0
awk '/^v / { n++; if ($2 == 12 && $3 == 0) at = n } /^vt / { t++; if (t == at) print $2 + 0, $3 + 0 }' \
  grid-uv.obj >corner.txt
has "^0 0$" corner.txt
expect 2 "$P" grid.obj -o grid-bad.obj --corner-vertices 12,0,156,168
has "counter-clockwise" err.txt
expect 2 "$P" grid.obj -o grid-bad.obj --corner-vertices 12,168,156,100000000
has "corner" err.txt
absent grid-bad.obj

# Several components: refused with a hint, or the largest kept.
expect 1 "$P" "$D/dirty-spider.obj" -o spider.obj
has "19 connected components" err.txt
has "largest" err.txt
absent spider.obj
expect 0 "$P" "$D/dirty-spider.obj" -o spider.obj --largest --json
cp out.txt spider.json
check spider.json "d['components'] == 19 and d['faces'] == 98 and d['flipped_triangles'] == 0"

# Non-manifold: refused, naming the element.
expect 1 "$P" "$D/dirty-wuson.obj" -o wuson.obj --largest
has "non-manifold vertices" err.txt
has "vertex [0-9]" err.txt
absent wuson.obj
[ "$(wc -l <err.txt)" = 1 ] && ok || bad "the error is not one line: $(cat err.txt)"

# NaN and garbage.
printf 'v 0 0 0\nv 1 0 0\nv nan 1 0\nf 1 2 3\n' >nan.obj
expect 1 "$P" nan.obj -o nan-out.obj
grep -q -i "nan\|non-finite\|finite" err.txt && ok || bad "NaN not named: $(cat err.txt)"
absent nan-out.obj
printf 'this is not a mesh\n' >junk.obj
expect 1 "$P" junk.obj -o junk-out.obj
absent junk-out.obj
expect 1 "$P" missing-file.obj -o missing-out.obj
absent missing-out.obj

# Usage errors exit 2.
expect 2 "$P" "$D/genus-bob.obj"
expect 2 "$P" "$D/genus-bob.obj" -o x.obj -m arap
has "method" err.txt
expect 2 "$P" "$D/genus-bob.obj" -o x.stl
expect 2 "$P" "$D/genus-bob.obj" -o x.obj --seam-grid 12
expect 2 "$P" "$D/genus-bob.obj" -o x.obj --binary
expect 2 "$P" "$D/genus-bob.obj" -o - --json
expect 2 "$P" "$D/genus-bob.obj" -o x.obj --corner-vertices 1,2,3
expect 2 "$P" --no-such-option
absent x.obj
expect 0 "$P" --version
has "gf-param" out.txt

cmd_end
