#!/bin/bash
# gf-field --merge refuses what a cluster run can leave behind, each with one
# clear line on stderr, exit 1 and no output: a missing band (in the middle
# and at the end), a duplicate (the same band twice, or two files of the same
# rows), overlapping bands (different splits), bands of another build (other
# n, other geometry image), a truncated band and a band file that is not
# there. And --dry-run, the estimate a scheduler's memory request is made
# from.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_field_merge
need_tools gf-param gf-gimage gf-field
rm -f ./*.exr ./*.json ./*.txt ./*.obj
bin=$GF_BIN
"$bin/gf-param" -q "$GF_TEST_DATA/closed-spot.obj" -o spot_uv.obj
"$bin/gf-gimage" -q --no-error --size 33 spot_uv.obj -o spot.exr
"$bin/gf-gimage" -q --no-error --size 17 spot_uv.obj -o small.exr
# n = 6: 216 rows; 4 bands of 54 rows.
"$bin/gf-field" -q spot.exr -n 6 -o oneshot.exr
for k in 1 2 3 4; do "$bin/gf-field" -q spot.exr -n 6 --tile "$k/4" -o "t$k.exr"; done
"$bin/gf-field" -q --merge t4.exr t2.exr t1.exr t3.exr -o all.exr && cmp -s all.exr oneshot.exr &&
  ok || bad "four tiles do not merge into the one-shot field"

# refused PATTERN BANDS...: exit 1, exactly one line on stderr matching
# PATTERN, nothing at the output.
refused() {
  local pattern=$1 rc=0
  shift
  rm -f m.exr
  "$bin/gf-field" --merge "$@" -o m.exr >out.txt 2>err.txt || rc=$?
  if [ "$rc" = 1 ] && [ "$(wc -l <err.txt)" = 1 ] && grep -q -- "$pattern" err.txt && [ ! -e m.exr ]; then
    ok
  else
    bad "--merge $* -> exit $rc, m.exr $([ -e m.exr ] && echo left || echo absent), stderr: $(cat err.txt)"
  fi
}

# Missing: band 3 of 4 (rows 108:162), and the last band.
refused "rows 108:162 are in no band (a band is missing)" t1.exr t2.exr t4.exr
refused "rows 162:216 are in no band (a band is missing)" t3.exr t2.exr t1.exr
# Duplicates: the same file twice; a second run of the same task.
cp t2.exr t2-again.exr
refused "t2.exr: rows 54:108 again, as in t2.exr (a duplicate band)" t1.exr t2.exr t2.exr t3.exr t4.exr
refused "t2-again.exr: rows 54:108 again, as in t2.exr (a duplicate band)" \
  t1.exr t2.exr t3.exr t2-again.exr t4.exr
# Overlaps: bands of two different splits.
"$bin/gf-field" -q spot.exr -n 6 --rows 100:216 -o r100.exr
"$bin/gf-field" -q spot.exr -n 6 --tile 1/3 -o third1.exr
refused "r100.exr: rows 100:216 overlap t2.exr (rows 54:108)" t1.exr t2.exr r100.exr
refused "t2.exr: rows 54:108 overlap third1.exr (rows 0:72)" third1.exr t2.exr t3.exr t4.exr
# Another build: other n; another geometry image.
"$bin/gf-field" -q spot.exr -n 5 --rows 75:150 -o n5.exr
refused "n5.exr: not a band of the same field as t1.exr: n = 5, not 6" t1.exr t2.exr n5.exr t4.exr
"$bin/gf-field" -q small.exr -n 6 --tile 3/4 -o small3.exr
refused "small3.exr: not a band of the same field as t1.exr: built from another geometry image" \
  t1.exr t2.exr small3.exr t4.exr
# What a writer without atomic files leaves: a band cut short. And a band
# that was never written.
head -c 2000 t3.exr >cut3.exr
refused "cut3.exr" t1.exr t2.exr cut3.exr t4.exr
refused "t9.exr" t1.exr t2.exr t9.exr t4.exr

# --dry-run: the estimate alone, no -o, nothing built. The table of 54 rows
# is 216 x 54 x 8 bytes; the rest (BVH, image planes, samples) is tens of kB
# for a 33 x 33 image (64 kB measured: the BVH's leaves hold their vertices).
"$bin/gf-field" --dry-run --json -n 6 --tile 2/4 spot.exr >dry.json 2>dry.txt && ok || bad "--dry-run"
check dry.json 'd["rows"] == [54, 108]' 'd["table_bytes"] == 216 * 54 * 8' \
  'd["table_bytes"] < d["memory_bytes"] < d["table_bytes"] + 100000' 'd["fits"] is True' \
  'd["max_memory_bytes"] == 4096 * 10**6'
has "rows 54:108 of the 216 x 216 table: needs 0.2 MB (table 0.1 MB)" dry.txt
expect_msg 1 "rows 0:864 of n = 12 need 6.0 MB, above --max-memory 5.0 MB" "$bin/gf-field" --dry-run -n 12 spot.exr --max-memory 5
expect_msg 2 "takes no" "$bin/gf-field" --merge --dry-run t1.exr -o m.exr
absent m.exr
cmd_end
