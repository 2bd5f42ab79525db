#!/bin/bash
# examples/field-tiles with real engines on this machine: parallel.sh (GNU
# parallel over local job slots, and its --sshloginfile branch with ':', this
# machine, as the one host) and the Makefile (make -j); each merge equals the
# one-shot field byte for byte. A rerun after a lost band computes only that
# band; a failing band stops the run with no field written.
set -eu
. "$GF_SRC/tests/support/cmdlib.sh"
cmd_begin cmd_cluster_parallel
need_tools gf-param gf-gimage gf-field
rm -rf ./*.exr ./*.bands ./*.txt ./*.obj out
bin=$GF_BIN
command -v parallel >/dev/null || { bad "GNU parallel is missing (Debian parallel, scripts/debian-packages.txt)"; cmd_end; }
tiles=$GF_SRC/examples/field-tiles
"$bin/gf-param" -q "$GF_TEST_DATA/closed-spot.obj" -o spot_uv.obj
"$bin/gf-gimage" -q --no-error --size 33 spot_uv.obj -o spot.exr
"$bin/gf-field" -q spot.exr -n 10 -o oneshot.exr
export GF_BIN=$bin

# Local job slots, two at a time.
JOBS=2 sh "$tiles/parallel.sh" spot.exr field.exr 10 5 >run.txt 2>&1 && ok || bad "parallel.sh: $(cat run.txt)"
has "merged 5 bands" run.txt
cmp -s field.exr oneshot.exr && ok || bad "parallel.sh: the merged field differs from the one-shot build"

# A lost band: the rerun computes that band only (the others keep their
# inodes: an atomic write would have replaced them).
before=$(stat -c %i field.bands/band-{1,2,4,5}-of-5.exr)
rm -f field.bands/band-3-of-5.exr field.exr
sh "$tiles/parallel.sh" spot.exr field.exr 10 5 >rerun.txt 2>&1 && ok || bad "rerun: $(cat rerun.txt)"
[ "$(stat -c %i field.bands/band-{1,2,4,5}-of-5.exr)" = "$before" ] && ok || bad "the rerun rebuilt finished bands"
cmp -s field.exr oneshot.exr && ok || bad "the rerun's merged field differs"

# The ssh branch (--sshloginfile, --basefile, --return, --cleanup) with ':',
# this machine, as the only host: the jobs run the command line a remote host
# would, in the bands' folder, with gf-field from PATH.
echo : >hosts.txt
PATH=$bin:$PATH HOSTS=hosts.txt sh "$tiles/parallel.sh" spot.exr ssh.exr 10 5 >ssh.txt 2>&1 && ok ||
  bad "parallel.sh with HOSTS: $(cat ssh.txt)"
cmp -s ssh.exr oneshot.exr && ok || bad "parallel.sh with HOSTS: the merged field differs"
absent ssh.bands/send-spot.exr

# A band that fails (the geometry image is not one): the run stops, exit 1,
# no band and no field left.
: >empty.exr
rc=0
sh "$tiles/parallel.sh" empty.exr bad.exr 10 5 >bad.txt 2>&1 || rc=$?
[ "$rc" != 0 ] && ok || bad "parallel.sh on an empty image: exit 0"
has "empty.exr" bad.txt
absent bad.exr
[ -z "$(ls bad.bands)" ] && ok || bad "a failed band left files: $(ls bad.bands)"

# The Makefile: make -j2, then `make check` (merge == one-shot).
make -s -C "$GF_SCRATCH" -f "$tiles/Makefile" GF_BIN="$bin" GIMAGE=spot.exr N=10 TILES=5 OUT=out -j2 check \
  >make.txt 2>&1 && ok || bad "make check: $(cat make.txt)"
has "merged bands == one-shot build" make.txt
cmp -s out/field.exr oneshot.exr && ok || bad "the Makefile's field differs"
[ -z "$(make -s -C "$GF_SCRATCH" -f "$tiles/Makefile" GF_BIN="$bin" GIMAGE=spot.exr N=10 TILES=5 OUT=out -n)" ] &&
  ok || bad "a second make is not a no-op"
cmd_end
