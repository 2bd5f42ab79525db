#!/bin/sh
# Builds a geometry field with GNU parallel, one band per job, then merges the
# bands into a file byte-identical to the one-shot `gf-field GIMAGE -o FIELD`.
#
#   sh parallel.sh GIMAGE.exr FIELD.exr [N] [TILES]
#
# runs the bands on this machine's job slots (JOBS of them, default one per
# core, each band on one thread). With HOSTS=FILE (one ssh login per line,
# ':' for this machine; see `man parallel`, --sshloginfile) the jobs go to
# those hosts instead: the geometry image is sent once to each host
# (--basefile), every band is brought back (--return) and the copies on the
# hosts are removed (--cleanup); every host needs gf-field on its PATH and
# rsync. For one host:  parallel --sshlogin user@node1 ... (the same options).
#
# The bands go to FIELD.bands/ beside FIELD.exr. Run it again after a failure:
# only the missing bands are computed (gf-field writes atomically, so a job
# killed mid-write leaves no file that looks finished). GF_BIN: the folder of
# gf-field (else PATH).
set -eu
usage="usage: parallel.sh GIMAGE.exr FIELD.exr [N] [TILES]"
gimage=${1:?$usage}
field=${2:?$usage}
n=${3:-48}
tiles=${4:-8}
gf_field=${GF_BIN:+$GF_BIN/}gf-field
case $gimage in /*) ;; *) gimage=$(pwd)/$gimage ;; esac
case $field in /*) ;; *) field=$(pwd)/$field ;; esac
case $gf_field in */*) gf_field=$(cd "$(dirname "$gf_field")" && pwd)/gf-field ;; esac
dir=${field%.exr}.bands
mkdir -p "$dir"

# The bands still to build, K from 1 to TILES (gf-field --tile K/TILES).
todo=$(k=1; while [ "$k" -le "$tiles" ]; do
  [ -e "$dir/band-$k-of-$tiles.exr" ] || echo "$k"
  k=$((k + 1))
done)

# --halt now,fail=1: the first failing band stops the others (run again).
if [ -n "$todo" ] && [ -z "${HOSTS:-}" ]; then
  echo "$todo" | parallel --will-cite -j "${JOBS:-100%}" --halt now,fail=1 \
    "'$gf_field' -q --n $n --tile {}/$tiles -j 1 '$gimage' -o '$dir'/band-{}-of-$tiles.exr"
elif [ -n "$todo" ]; then
  # Over ssh: the jobs run in each host's home folder, the returned bands are
  # written relative to this folder.
  base=$(basename "$gimage")
  cp -f "$gimage" "$dir/send-$base"
  hosts=$(cd "$(dirname "$HOSTS")" && pwd)/$(basename "$HOSTS")
  (cd "$dir" && echo "$todo" | parallel --will-cite --sshloginfile "$hosts" \
    --basefile "send-$base" --return "band-{}-of-$tiles.exr" --cleanup --halt now,fail=1 \
    "gf-field -q --n $n --tile {}/$tiles send-$base -o band-{}-of-$tiles.exr")
  rm -f "$dir/send-$base"
fi

bands=$(k=1; while [ "$k" -le "$tiles" ]; do
  echo "$dir/band-$k-of-$tiles.exr"
  k=$((k + 1))
done)
# The merge streams the bands (a few chunks in memory) and names any band that
# is missing, duplicated, overlapping or from another build.
# shellcheck disable=SC2086
(IFS='
'; "$gf_field" -q --merge $bands -o "$field")
echo "parallel.sh: merged $tiles bands into $field" >&2
