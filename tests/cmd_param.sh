#!/bin/bash
# gf-param: OBJ and PLY out, --json keys and values, determinism, the
# largest-component option, and bad input or usage failing cleanly with the
# documented exit status and no output file left behind.
set -eu
mkdir -p "$GF_SCRATCH"
cd "$GF_SCRATCH"
rm -f ./*.obj ./*.ply ./*.json ./*.txt
pass=0
fail=0
ok() { pass=$((pass + 1)); }
bad() { fail=$((fail + 1)); echo "FAIL: $*" >&2; }
P="$GF_BIN/gf-param"
I="$GF_BIN/gf-inspect"
D="$GF_TEST_DATA"

# expect RC CMD...: runs CMD, stdout to out.txt, stderr to err.txt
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
absent() { if [ ! -e "$1" ]; then ok; else bad "$1 was left behind"; fi; }
json() { python3 -c "import json,sys; d=json.load(open('$1')); print($2)"; }
check() { # check FILE PYTHON-EXPR: the expression over d must be True
  local v
  v=$(json "$1" "$2")
  if [ "$v" = "True" ]; then ok; else bad "$1: $2 is $v"; fi
}

# A closed genus-1 mesh: OBJ out, JSON report.
expect 0 "$P" "$D/genus-bob.obj" -o bob.obj --json --augment 0 --iterations 3
cp out.txt bob.json
check bob.json "d['genus'] == 1 and d['boundary_loops'] == 0 and d['faces'] == 10688"
check bob.json "d['flipped_triangles'] == 0 and d['degenerate_triangles'] == 0"
check bob.json "d['method'] == 'stretch' and d['fallback'] is False"
check bob.json "1 <= d['qc_mean'] <= d['qc_max'] and d['stretch_l2'] >= 1"
check bob.json "d['cut_edges'] > 0 and d['cut_length'] > 0 and d['seam_pairs'] >= 2"
check bob.json "d['seconds'] > 0 and set(d['seconds_steps']) == {'prepare','cut','layout','solve','check'}"
check bob.json "d['output_vertices'] > d['vertices'] and d['output_faces'] >= d['faces']"
has "vt " bob.obj
[ -s bob.obj ] && ok || bad "bob.obj is empty"
# The output is one disk with uv, no flips (gf-inspect reads it back).
expect 0 "$I" --json bob.obj
cp out.txt inspect.json
check inspect.json "d['has_uv'] and d['flipped_triangles'] == 0 and d['uv_outside_unit_square'] == 0"
check inspect.json "d['boundary_loops'] == 1 and d['components'] == 1 and d['euler'] == 1"

# Deterministic: the same bytes twice, and for any thread count.
expect 0 "$P" "$D/genus-bob.obj" -o bob2.obj -q -j 1 --augment 0 --iterations 3
cmp -s bob.obj bob2.obj && ok || bad "two runs differ"
expect 0 "$P" "$D/genus-bob.obj" -o bob3.obj -q -j 2 --augment 0 --iterations 3
cmp -s bob.obj bob3.obj && ok || bad "-j 1 and -j 2 differ"
[ ! -s err.txt ] && ok || bad "-q printed: $(cat err.txt)"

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
  check "mask-$m.json" "d['flipped_triangles'] == 0 and d['boundary_loops'] == 7"
done
# Standard output.
expect 0 "$P" "$D/genus-bob.obj" -o - -q --augment 0 --iterations 2
has "^vt " out.txt

# Fixed corners on a disk: the terrain's four corners, counter-clockwise;
# the first lands on uv (0, 0).
expect 0 "$P" "$D/disk-mountain.obj" -o mountain.obj -q --iterations 1 --augment 0 \
  --corner-vertices 1,318,319,2
python3 - "$D/disk-mountain.obj" mountain.obj >corner.txt <<'EOF'
import struct, sys
f32 = lambda x: struct.unpack('f', struct.pack('f', float(x)))[0]
src = [l.split()[1:4] for l in open(sys.argv[1]) if l.startswith('v ')]
want = tuple(f32(x) for x in src[1])
lines = open(sys.argv[2]).read().split('\n')
v = [tuple(f32(x) for x in l.split()[1:4]) for l in lines if l.startswith('v ')]
vt = [l.split()[1:3] for l in lines if l.startswith('vt ')]
print(' '.join(str(float(x)) for x in vt[v.index(want)]))
EOF
has "^0.0 0.0$" corner.txt
expect 2 "$P" "$D/disk-mountain.obj" -o mountain-bad.obj --corner-vertices 1,2,319,318
has "counter-clockwise" err.txt
expect 2 "$P" "$D/disk-mountain.obj" -o mountain-bad.obj --corner-vertices 1,318,319,100000000
has "corner" err.txt
absent mountain-bad.obj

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

echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
