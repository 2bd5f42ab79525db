#!/bin/bash
# examples/Makefile builds every available stage, in parallel, and
# incrementally: touching one mesh rebuilds only that mesh's chain.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_examples
rm -rf meshes out
mkdir meshes
# Two small meshes keep this quick.
cp "$GF_TEST_DATA/genus-bob.obj" meshes/a.obj
cp "$GF_TEST_DATA/holes-face-mask.off" meshes/b.off
mk() { make -s -f "$GF_SRC/examples/Makefile" GF_BIN="$GF_BIN" MESH_DIR=meshes MESHES="a b" OUT=out GIMAGE_SIZE=65 FIELD_N=8 "$@"; }
mk -j2 >make.log 2>&1 && ok || { bad "make -j2"; cat make.log >&2; }
mk inspect >>make.log 2>&1 && ok || bad "make inspect"
[ -s out/a.inspect.json ] && [ -s out/b.inspect.json ] && ok || bad "inspect outputs"
python3 -c 'import json; assert json.load(open("out/a.inspect.json"))["genus"] == 1' && ok || bad "inspect content"
built=$(ls out | grep -v inspect | sort | tr '\n' ' ')
echo "built: $built"
# Nothing to do on a second run.
[ -z "$(mk -n all)" ] && ok || bad "second run is not a no-op: $(mk -n all)"
# Touch one mesh: only its chain is rebuilt.
sleep 1
touch meshes/a.obj
plan=$(mk -n all inspect)
if [ -n "$built" ]; then
  echo "$plan" | grep -q "meshes/a.obj" && ok || bad "touched mesh not rebuilt: $plan"
elif [ -x "$GF_BIN/gf-param" ]; then
  bad "gf-param is built, but examples/Makefile built no stage"
else
  skip_part "gf-param is not built in $GF_BIN: no stage to build, the rebuild checks skipped"
fi
echo "$plan" | grep -q "b\.off\|out/b\." && bad "untouched mesh rebuilt: $plan" || ok
# An option change rebuilds what it affects (the stamp files), nothing else.
mk all >>make.log 2>&1 && ok || bad "make after the touch"
plan=$(mk -n all FIELD_N=6)
echo "$plan" | grep -q "gf-field.*--n 6" && ok || bad "FIELD_N=6 rebuilds no field: $plan"
echo "$plan" | grep -q "gf-gimage\|gf-param" && bad "FIELD_N=6 rebuilt an earlier stage: $plan" || ok
# Mesh paths in MESHES; what is missing is said up front.
make -s -f "$GF_SRC/examples/Makefile" GF_BIN="$GF_BIN" MESHES="meshes/a.obj" OUT=out2 GIMAGE_SIZE=65 FIELD_N=8 -n all >plan.txt 2>&1 &&
  grep -q "out2/a.gfp\|gf-param.*meshes/a.obj" plan.txt && ok || bad "MESHES as paths: $(cat plan.txt)"
mkdir -p empty
rc=0; make -s -C empty -f "$GF_SRC/examples/Makefile" GF_BIN="$GF_BIN" >err.txt 2>&1 || rc=$?
[ "$rc" != 0 ] && grep -q "no meshes" err.txt && ok || bad "no meshes: exit $rc: $(cat err.txt)"
rc=0; env -u GF_BIN PATH=/usr/bin:/bin make -s -f "$GF_SRC/examples/Makefile" MESH_DIR=meshes OUT=out3 >err.txt 2>&1 || rc=$?
[ "$rc" != 0 ] && grep -q "not on PATH.*GF_BIN" err.txt && ok || bad "no gf on PATH: exit $rc: $(cat err.txt)"
rc=0; make -s -f "$GF_SRC/examples/Makefile" GF_BIN=/nonexistent MESH_DIR=meshes OUT=out3 >err.txt 2>&1 || rc=$?
[ "$rc" != 0 ] && grep -q "no gf-param in GF_BIN" err.txt && ok || bad "bad GF_BIN: exit $rc: $(cat err.txt)"
# examples/ copied out of gf's source tree (no meshes of one's own there):
# make scenes plans every object from the scenes' meshes, which travel along
# in examples/meshes, the scenes' own mesh lines too; a missing mesh is said.
mkdir -p copy && cp -r "$GF_SRC/examples/Makefile" "$GF_SRC/examples/meshes" copy/ &&
  mkdir -p copy/scenes && cp "$GF_SRC"/examples/scenes/Makefile "$GF_SRC"/examples/scenes/*.scene copy/scenes/ &&
  ok || bad "copy examples/"
rc=0; make -s -C copy -n scenes GF_BIN="$GF_BIN" >plan.txt 2>&1 || rc=$?
[ "$rc" = 0 ] && [ "$(grep -c 'gf-param.*\.\./meshes/' plan.txt)" = 7 ] && ok ||
  bad "make scenes outside the tree: exit $rc: $(head -3 plan.txt)"
for f in copy/scenes/*.scene; do
  sed -n 's/^object .* mesh \([^ ]*\).*/\1/p' "$f" | while read -r m; do
    [ -f "copy/scenes/$m" ] || echo "$f: $m"
  done
done >missing.txt
[ -s missing.txt ] && bad "scene meshes missing outside the tree: $(cat missing.txt)" || ok
rc=0; make -s -C copy/scenes -n objects MESH_DIR=nowhere GF_BIN="$GF_BIN" >err.txt 2>&1 || rc=$?
[ "$rc" != 0 ] && grep -q "no such mesh: nowhere/closed-spot.obj.*MESH_DIR = nowhere" err.txt && ok ||
  bad "a missing scene mesh: exit $rc: $(cat err.txt)"
cmd_end
