#!/bin/sh
# Builds a geometry field with GNU parallel: one band per job, spread over the
# hosts in HOSTS (a file with one ssh login per line, ':' for this machine),
# the geometry image sent to each host and every band brought back, then the
# bands merged here.
#
#   sh parallel.sh GIMAGE.exr FIELD.exr [N] [TILES] [HOSTS]
#
# Every host needs gf-field on its PATH.
set -eu
gimage=${1:?usage: parallel.sh GIMAGE.exr FIELD.exr [N] [TILES] [HOSTS]}
field=${2:?usage: parallel.sh GIMAGE.exr FIELD.exr [N] [TILES] [HOSTS]}
n=${3:-48}
tiles=${4:-8}
hosts=${5:-hosts.txt}
base=$(basename "$gimage")
dir=$(dirname "$field")
cd "$dir"
cp -f "$gimage" "./$base" 2>/dev/null || true

# --basefile copies the image once per host; --return fetches each band;
# --cleanup removes the copies on the hosts. {} is the job number (1-based,
# as --tile K/N wants). --halt stops at the first failure.
seq 1 "$tiles" | parallel --sshloginfile "$hosts" --basefile "$base" \
  --return "band-{}-of-$tiles.exr" --cleanup --halt now,fail=1 \
  "gf-field -q --n $n --tile {}/$tiles $base -o band-{}-of-$tiles.exr"

bands=$(seq 1 "$tiles" | sed "s/.*/band-&-of-$tiles.exr/")
# shellcheck disable=SC2086
gf-field -q --merge $bands -o "$(basename "$field")"
echo "merged $tiles bands into $field"
