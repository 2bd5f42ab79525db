#!/bin/bash
# Issue 14: gf-field --target-error. Its choice (the smallest n of the
# ladder whose lookup error meets the target) meets the target on rays it
# was not chosen on (other seeds) and the n below it does not; the field
# written is the one --n gives; the errors are the same for any thread
# count; bad values are bad usage (exit 2). Small: a 33x33 torus, n <= 12,
# 4096 to 8192 rays.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_target
need_tools gf-param gf-gimage gf-field
B=$GF_BIN
M=$GF_SRC/examples/meshes

"$B/gf-param" -q "$M/torus.obj" -o torus.uv.obj
"$B/gf-gimage" -q --size 33 torus.uv.obj -o torus.exr

# ---- gf-field --target-error: bad values are bad usage (exit 2) ---------------
for v in 0 -0.1 1.5 abc nan inf ""; do
  expect_msg 2 "target-error" "$B/gf-field" --target-error "$v" torus.exr -o t.exr
done
expect_msg 2 "exclude" "$B/gf-field" --target-error 0.1 --n 8 torus.exr -o t.exr
expect_msg 2 "lookup" "$B/gf-field" --target-error 0.1 --lookup cubic torus.exr -o t.exr
expect_msg 2 "ascend" "$B/gf-field" --target-error 0.1 --ladder 8,4 torus.exr -o t.exr
expect_msg 2 "ladder" "$B/gf-field" --target-error 0.1 --ladder 1,4 torus.exr -o t.exr
expect_msg 2 "go with --target-error" "$B/gf-field" --lookup linear torus.exr -o t.exr
expect_msg 2 "whole field" "$B/gf-field" --target-error 0.1 --rows 0:10 torus.exr -o t.exr
absent t.exr

# ---- Its choice ----------------------------------------------------------------
# Linear on the 33x33 torus, 4096 rays (seed 1), wrong fractions measured:
# n = 4: 0.72, 6: 0.48, 8: 0.31, 12: 0.15. Target 0.4: n = 8, with 0.09 to
# spare on either side (a few times the noise of 4096 rays, 0.007).
expect 0 "$B/gf-field" --target-error 0.4 --lookup linear --rays 4096 --ladder 4,6,8,12 \
  --json -q torus.exr -o t8.exr
cp out.txt choice.json
check choice.json "d['target']['chosen_n'] == 8" "d['n'] == 8" \
  "[t['n'] for t in d['target']['tried']] == [4, 6, 8]" \
  "all(t['error'] > 0.4 for t in d['target']['tried'][:-1])" \
  "d['target']['tried'][-1]['error'] <= 0.4" "d['target']['lookup'] == 'linear'" \
  "d['target']['metric'] == 'wrong_fraction'"
# The same choice on other rays (seeds 2 and 3): n = 8 meets the target
# there too (exit 0 with the ladder 8 alone), n = 6 does not (exit 1).
for seed in 2 3; do
  expect 0 "$B/gf-field" --target-error 0.4 --lookup linear --rays 4096 --ladder 8 --seed $seed \
    --json -q torus.exr -o t8b.exr
  cp out.txt seed$seed.json
  check seed$seed.json "d['target']['tried'][0]['error'] <= 0.4" "d['target']['seed'] == $seed"
  expect_msg 1 "no n up to 6 meets" "$B/gf-field" --target-error 0.4 --lookup linear --rays 4096 \
    --ladder 6 --seed $seed torus.exr -o t6.exr
done
absent t6.exr
# The field written is the n = 8 field itself: byte-identical to --n 8.
"$B/gf-field" -q --n 8 torus.exr -o n8.exr
if cmp -s t8.exr n8.exr; then ok; else bad "the --target-error field differs from --n 8"; fi
# Any thread count: the same errors.
expect 0 "$B/gf-field" --target-error 0.4 --lookup linear --rays 4096 --ladder 4,6,8,12 \
  --json -q -j 1 torus.exr -o t8j.exr
cp out.txt j1.json
check j1.json "[t['error'] for t in d['target']['tried']] == \
[t['error'] for t in json.load(open('choice.json'))['target']['tried']]"
# Refine on the torus is nearly exact from n = 2 on (measured 0.00037 with
# 32768 rays): the default ladder starts at 4 and stops there.
expect 0 "$B/gf-field" --target-error 0.005 --rays 8192 --json -q torus.exr -o r.exr
cp out.txt refine.json
check refine.json "d['target']['chosen_n'] == 4" "d['target']['lookup'] == 'refine'" \
  "d['target']['tried'][0]['exact_hits'] > 1000"

cmd_end
