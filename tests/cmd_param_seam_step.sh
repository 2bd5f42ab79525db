#!/bin/bash
# gf-param's seam step L (formats/mesh-uv.md §3): --seam-step sets it,
# --seam-grid (its former name) is the same option, --json reports the L used
# as seam_grid, and a step that is no power of two is a usage error.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_param_seam_step
rm -f ./*.obj ./*.json
P="$GF_BIN/gf-param"
D="$GF_TEST_DATA"

expect 0 "$P" "$D/holes-face-mask.off" -o step.obj --json --seam-step 64 --augment 0 --iterations 2
cp out.txt step.json
# measured: seam_grid 64 on this mesh (nothing forces a larger one)
check step.json "d['seam_step'] == d['seam_grid'] == 64 and d['seam_pairs'] >= 1"
expect 0 "$P" "$D/holes-face-mask.off" -o grid.obj --json --seam-grid 64 --augment 0 --iterations 2
cp out.txt grid.json
check grid.json "d['seam_grid'] == 64"
cmp -s step.obj grid.obj && ok || bad "--seam-grid differs from --seam-step"
expect 0 "$P" "$D/holes-face-mask.off" -o default.obj --json --augment 0 --iterations 2
cp out.txt default.json
check default.json "d['seam_grid'] == 32"
expect 2 "$P" "$D/holes-face-mask.off" -o x.obj --seam-step 48
absent x.obj
cmd_end
