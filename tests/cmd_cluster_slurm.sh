#!/bin/bash
# examples/field-tiles/slurm.sh on a real, single-node Slurm (Debian's
# slurm-wlm and munge, brought up in the scratch folder by
# tests/support/slurm.sh): the bands run as an array job (sbatch --wait
# --array), the merge as a job after them, and the merged field equals the
# one-shot build byte for byte. A rerun after a lost band submits only that
# band; a band that fails makes the driver fail and leaves no field.
# Skipped (77) only when not root.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
. "$GF_SRC/tests/support/slurm.sh"
cmd_begin cmd_cluster_slurm
need_tools gf-param gf-gimage gf-field
rm -rf ./*.exr ./*.bands ./*.txt ./*.obj
bin=$GF_BIN
slurm_up "$GF_SCRATCH/slurm"

"$bin/gf-param" -q "$GF_TEST_DATA/closed-spot.obj" -o spot_uv.obj
"$bin/gf-gimage" -q --no-error --size 33 spot_uv.obj -o spot.exr
# n = 10: 600 x 600 entries; 5 bands, more than the node's cores, so the
# array queues.
"$bin/gf-field" -q spot.exr -n 10 -o oneshot.exr

# gf-field's estimate, which slurm.sh turns into --mem.
"$bin/gf-field" --dry-run --json -n 10 --rows 0:120 spot.exr >est.json 2>est.txt && ok || bad "--dry-run"
check est.json 'd["rows"] == [0, 120]' 'd["table_bytes"] == 600 * 120 * 8' \
  'd["table_bytes"] < d["memory_bytes"] < d["table_bytes"] + 200000' 'd["fits"] is True'
has "needs .* MB (table .* MB)" est.txt

export GF_BIN=$bin
if WAIT=1 sh "$GF_SRC/examples/field-tiles/slurm.sh" spot.exr field.exr 10 5 >run.txt 2>&1; then ok; else
  bad "slurm.sh: $(tail -n 5 run.txt)"
  tail -n 20 "$slurm_dir/slurmctld.log" >&2
fi
has "bands 1,2,3,4,5 of 5" run.txt
has "merged 5 bands" run.txt
# Every task ran under Slurm, with the memory the estimate asked for.
ls field.bands/band-{1,2,3,4,5}-of-5.exr >/dev/null && ok || bad "bands: $(ls field.bands)"
cmp -s field.exr oneshot.exr && ok || bad "the merged field differs from the one-shot build"
# Slurm's record of every finished job (jobcomp/filetxt): five array tasks
# of gf-band, completed, each granted the memory the estimate asked for (the
# largest band, 120 rows, plus a quarter and 64 MB: slurm.sh's rule), then
# the merge.
mem=$(sed -n 's/.*"memory_bytes": *\([0-9]*\).*/\1/p' est.json)
mem=$((mem / 1000000 * 5 / 4 + 64))
has "$mem MB and 1 cores each" run.txt
[ "$(grep -c "Name=gf-band JobState=COMPLETED .*Tres=cpu=1,mem=${mem}M.* ArrayTaskId=[1-5] " \
  "$slurm_dir/jobcomp.txt")" = 5 ] && ok || bad "jobcomp: $(cat "$slurm_dir/jobcomp.txt")"
has "Name=gf-merge JobState=COMPLETED" "$slurm_dir/jobcomp.txt"

# A lost band (a node that died): the rerun submits that band only, then merges.
rm -f field.bands/band-3-of-5.exr field.exr
WAIT=1 sh "$GF_SRC/examples/field-tiles/slurm.sh" spot.exr field.exr 10 5 >rerun.txt 2>&1 && ok ||
  bad "slurm.sh rerun: $(tail -n 5 rerun.txt)"
has "bands 3 of 5" rerun.txt
cmp -s field.exr oneshot.exr && ok || bad "the rerun's merged field differs"

# Tasks that fail: the array is held (SBATCH_FLAGS=--hold) while its
# geometry image breaks (truncated), then released. The driver fails and
# names the logs, the tasks' logs name the file, the merge never runs and no
# field is written.
rm -rf broken.bands
cp spot.exr b.exr
rc=0
SBATCH_FLAGS=--hold WAIT=1 sh "$GF_SRC/examples/field-tiles/slurm.sh" b.exr broken.exr 10 5 \
  >fail.txt 2>&1 &
driver=$!
i=0
until [ -n "$(squeue -h -t PD -n gf-band -o %F 2>/dev/null)" ] || [ $i -ge 300 ]; do
  sleep 0.1
  i=$((i + 1))
done
: >b.exr
scontrol release "$(squeue -h -n gf-band -o %F | head -n 1)" && ok || bad "scontrol release"
wait $driver || rc=$?
[ "$rc" = 1 ] && ok || bad "slurm.sh with failing tasks: exit $rc: $(cat fail.txt)"
has "a band failed (logs: .*broken.bands/band-\*.log)" fail.txt
has "Name=gf-band JobState=FAILED" "$slurm_dir/jobcomp.txt"
has "b.exr" broken.bands/band-1.log
absent broken.exr
# Run again with the image repaired: every band is still missing, so all are
# submitted, and merged.
cp spot.exr b.exr
WAIT=1 sh "$GF_SRC/examples/field-tiles/slurm.sh" b.exr broken.exr 10 5 >fix.txt 2>&1 && ok ||
  bad "slurm.sh after the failure: $(tail -n 5 fix.txt)"
has "bands 1,2,3,4,5 of 5" fix.txt
cmp -s broken.exr oneshot.exr && ok || bad "the field built after the failure differs"

# A band from another build (another geometry image) in the folder: only the
# merge job is submitted; it fails with one line naming that band.
"$bin/gf-gimage" -q --no-error --size 17 spot_uv.obj -o other.exr
"$bin/gf-field" -q other.exr -n 10 --tile 2/5 -o broken.bands/band-2-of-5.exr
rm -f broken.exr
rc=0
WAIT=1 sh "$GF_SRC/examples/field-tiles/slurm.sh" b.exr broken.exr 10 5 >mixed.txt 2>&1 || rc=$?
[ "$rc" = 1 ] && ok || bad "slurm.sh with a foreign band: exit $rc: $(cat mixed.txt)"
has "band-2-of-5.exr: not a band of the same field as .*band-1-of-5.exr: built from another geometry image" mixed.txt
grep -q "bands .* of 5" mixed.txt && bad "bands were resubmitted: $(cat mixed.txt)" || ok
absent broken.exr

cmd_end
