#!/bin/bash
# An asset farm: many meshes to .gfp (gf-param, gf-gimage, gf-field, gf-pack)
# with make -j (examples/Makefile) and as a Slurm array, one mesh per task
# (examples/field-tiles/farm.sh, on a single-node Slurm brought up by
# tests/support/slurm.sh): the same bytes both ways. Faults: builds killed at
# any moment (SIGKILL, the whole process group) leave no file that looks
# finished, and a rerun completes them; a failing mesh fails its task only,
# named in its log; a rerun submits only the meshes without a .gfp.
# Skipped (77) only when not root.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
. "$GF_SRC/tests/support/slurm.sh"
cmd_begin cmd_asset_farm
need_tools gf-param gf-gimage gf-field gf-pack
rm -rf meshes out-* ./*.txt ./*.exr
bin=$GF_BIN
rules=$GF_SRC/examples/Makefile
farm=$GF_SRC/examples/field-tiles/farm.sh
export GF_BIN=$bin GIMAGE_SIZE=33 FIELD_N=6

# Six small meshes: height fields (disks) and closed lat-long spheres.
grid() {
  awk -v k="$2" -v a="$3" 'BEGIN { for (j = 0; j <= k; j++) for (i = 0; i <= k; i++)
      printf "v %.6f %.6f %.6f\n", i / k, j / k, a * sin(3.1 * i / k) * sin(2.3 * j / k)
    for (j = 0; j < k; j++) for (i = 0; i < k; i++) { v = j * (k + 1) + i + 1
      printf "f %d %d %d\nf %d %d %d\n", v, v + 1, v + k + 2, v, v + k + 2, v + k + 1 } }' >"$1"
}
sphere() {
  awk -v k="$2" -v s="$3" 'BEGIN { pi = 3.14159265358979; m = 2 * k
    print "v 0 0 " s
    for (j = 1; j < k; j++) for (i = 0; i < m; i++) { t = pi * j / k; p = 2 * pi * i / m
      printf "v %.6f %.6f %.6f\n", sin(t) * cos(p), sin(t) * sin(p) * (1 + 0.3 * s), s * cos(t) }
    print "v 0 0 " (-s); last = (k - 1) * m + 2
    for (i = 0; i < m; i++) printf "f 1 %d %d\n", 2 + i, 2 + (i + 1) % m
    for (j = 1; j < k - 1; j++) for (i = 0; i < m; i++) {
      a = 2 + (j - 1) * m + i; b = 2 + (j - 1) * m + (i + 1) % m
      printf "f %d %d %d\nf %d %d %d\n", a, a + m, b + m, a, b + m, b }
    a = 2 + (k - 2) * m
    for (i = 0; i < m; i++) printf "f %d %d %d\n", last, a + (i + 1) % m, a + i }' >"$1"
}
mkdir meshes
grid meshes/grid-a.obj 12 0.3
grid meshes/grid-b.obj 16 0.5
grid meshes/grid-c.obj 9 0.1
sphere meshes/ball-a.obj 8 1
sphere meshes/ball-b.obj 10 0.7
sphere meshes/ball-c.obj 6 1.3
names="grid-a grid-b grid-c ball-a ball-b ball-c"
for m in $names; do echo "$PWD/meshes/$m.obj"; done >list.txt
mk() { make -s -f "$rules" GF_BIN="$bin" MESH_DIR=meshes MESHES="$names" "$@"; }

# make -j2: the reference.
mk OUT=out-make -j2 >make.txt 2>&1 && ok || bad "make -j2: $(cat make.txt)"
[ "$(ls out-make/*.gfp | wc -l)" = 6 ] && ok || bad "make -j2 built $(ls out-make)"

# Killed at any moment: make and every gf command it runs (the process group)
# get SIGKILL after D seconds. Whatever is left under a final name equals the
# reference (no half-written file looks finished), nothing else is left but
# make's own folder, and a rerun of make completes the farm.
killed=0
for d in 0.2 0.5 0.9 1.4; do
  rm -rf out-kill
  setsid make -s -f "$rules" GF_BIN="$bin" MESH_DIR=meshes MESHES="$names" OUT=out-kill -j2 \
    >/dev/null 2>&1 &
  pid=$!
  sleep "$d"
  kill -KILL -- -"$pid" 2>/dev/null && killed=$((killed + 1))
  wait "$pid" 2>/dev/null || true
  sleep 0.2 # the group's last processes die
  for f in out-kill/* out-kill/.[!.]*; do
    [ -e "$f" ] || continue
    cmp -s "$f" "out-make/${f#out-kill/}" || bad "killed after $d s: $f looks finished but is not"
  done
  ok
  mk OUT=out-kill -j2 >rerun.txt 2>&1 && ok || bad "make after the kill: $(cat rerun.txt)"
  for m in $names; do cmp -s "out-kill/$m.gfp" "out-make/$m.gfp" || bad "after the kill at $d s: $m.gfp differs"; done
done
# A timer that fires after make ended kills nothing; at least one must land.
[ "$killed" -ge 1 ] && ok || bad "no kill landed while make ran"

# The Slurm array, one mesh per task: the same bytes as make.
slurm_up "$GF_SCRATCH/slurm"
WAIT=1 sh "$farm" list.txt out-slurm >farm.txt 2>&1 && ok || bad "farm.sh: $(cat farm.txt)"
has "meshes 1,2,3,4,5,6 of .*list.txt" farm.txt
for m in $names; do cmp -s "out-slurm/$m.gfp" "out-make/$m.gfp" && ok || bad "Slurm's $m.gfp differs from make's"; done
[ "$(grep -c "Name=gf-farm JobState=COMPLETED .* ArrayTaskId=[1-6] " "$slurm_dir/jobcomp.txt")" = 6 ] &&
  ok || bad "jobcomp: $(cat "$slurm_dir/jobcomp.txt")"

# Nothing to do on a second run; a lost .gfp (and its field): only that
# mesh's task, which resumes at the field.
WAIT=1 sh "$farm" list.txt out-slurm >again.txt 2>&1 && ok || bad "farm.sh again: $(cat again.txt)"
has "every mesh of .* has its .gfp" again.txt
rm -f out-slurm/ball-b.gfp out-slurm/ball-b.field.exr
uv_inode=$(stat -c %i out-slurm/ball-b.uv.obj)
WAIT=1 sh "$farm" list.txt out-slurm >lost.txt 2>&1 && ok || bad "farm.sh after a loss: $(cat lost.txt)"
has "meshes 5 of " lost.txt
cmp -s out-slurm/ball-b.gfp out-make/ball-b.gfp && ok || bad "the rebuilt ball-b.gfp differs"
[ "$(stat -c %i out-slurm/ball-b.uv.obj)" = "$uv_inode" ] && ok || bad "the task redid ball-b's parameterization"

# A task cancelled while it runs (scancel: SIGTERM, then SIGKILL): nothing
# that looks finished; the rerun completes the farm.
rm -f out-slurm/grid-b.* out-slurm/ball-c.*
sh "$farm" list.txt out-slurm >submit.txt 2>&1 && ok || bad "farm.sh, no wait: $(cat submit.txt)"
job=$(sed -n 's/.*submitted array \([0-9]*\).*/\1/p' submit.txt)
i=0
until squeue -h -j "$job" -t R 2>/dev/null | grep -q . || [ $i -ge 100 ]; do sleep 0.05; i=$((i + 1)); done
scancel "$job" 2>/dev/null || true # it may have finished already
i=0
while squeue -h -j "$job" 2>/dev/null | grep -q . && [ $i -lt 300 ]; do sleep 0.1; i=$((i + 1)); done
for f in out-slurm/grid-b.* out-slurm/ball-c.*; do
  [ -e "$f" ] || continue
  cmp -s "$f" "out-make/${f#out-slurm/}" || bad "cancelled: $f looks finished but is not"
done
WAIT=1 sh "$farm" list.txt out-slurm >resume.txt 2>&1 && ok || bad "farm.sh after scancel: $(cat resume.txt)"
for m in $names; do cmp -s "out-slurm/$m.gfp" "out-make/$m.gfp" || bad "after scancel: $m.gfp differs"; done

# A mesh that fails (19 components: gf-param maps one): its task fails with
# the reason in its log, the others succeed, the driver fails.
cp "$GF_TEST_DATA/dirty-spider.obj" meshes/
{ cat list.txt; echo "$PWD/meshes/dirty-spider.obj"; } >list2.txt
rc=0
WAIT=1 sh "$farm" list2.txt out-slurm2 >fail.txt 2>&1 || rc=$?
[ "$rc" = 1 ] && ok || bad "farm.sh with a bad mesh: exit $rc: $(cat fail.txt)"
has "a task failed (logs: .*out-slurm2/logs/)" fail.txt
has "connected components" out-slurm2/logs/task-7.log
has "Name=gf-farm JobState=FAILED .* ArrayTaskId=7 " "$slurm_dir/jobcomp.txt"
for m in $names; do cmp -s "out-slurm2/$m.gfp" "out-make/$m.gfp" || bad "with a bad mesh: $m.gfp differs"; done
absent out-slurm2/dirty-spider.uv.obj
# Usage faults, before anything is submitted.
{ cat list.txt; echo "$PWD/meshes/grid-a.obj"; } >dup.txt
expect_msg 1 "base names listed twice: grid-a" sh "$farm" dup.txt out-dup
echo "meshes/grid-a.obj" >rel.txt
expect_msg 1 "is not an absolute path" sh "$farm" rel.txt out-rel
cmd_end
