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
cmd_end
