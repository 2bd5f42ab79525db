#!/bin/sh
# Builds a geometry field as a Slurm array job, one band per task, then merges
# the bands into a file byte-identical to the one-shot `gf-field GIMAGE -o FIELD`.
#
#   sh slurm.sh GIMAGE.exr FIELD.exr [N] [TILES]
#
# submits the array (task K computes band K of TILES, K = SLURM_ARRAY_TASK_ID)
# and a merge job that starts when every band has succeeded, and returns. With
# WAIT=1 it waits (sbatch --wait) for the array, then for the merge, and fails
# if a band or the merge failed. Run it again after a failure: only the bands
# whose file is missing are submitted (gf-field writes atomically, so a task
# killed mid-write leaves no file that looks finished).
#
# GIMAGE.exr and FIELD.exr's folder must be on a file system every node sees
# (the bands go to FIELD.bands/ beside FIELD.exr, with one log per task).
# Environment: GF_BIN (folder of gf-field, else PATH), CPUS (cores per task,
# default 1), PARTITION, SBATCH_FLAGS (more sbatch options), WAIT=1.
#
# Memory: each task asks for what `gf-field --dry-run --json` estimates for its
# band (memory_bytes: the band's table plus the BVH, the image's planes and the
# sample points), plus a quarter and 64 MB for the process and the writer.
#
# Slurm runs this same file for each task as
#   sbatch --array=1-TILES slurm.sh --band GIMAGE.exr DIR N TILES
set -eu
gf_field=${GF_BIN:+$GF_BIN/}gf-field

if [ "${1:-}" = --band ]; then
  # One task of the array: band SLURM_ARRAY_TASK_ID of TILES.
  gimage=$2 dir=$3 n=$4 tiles=$5
  k=${SLURM_ARRAY_TASK_ID:?--band runs as a task of a Slurm array (sbatch --array)}
  exec "$gf_field" -q --n "$n" --tile "$k/$tiles" -j "${SLURM_CPUS_PER_TASK:-1}" \
    "$gimage" -o "$dir/band-$k-of-$tiles.exr"
fi

usage="usage: slurm.sh GIMAGE.exr FIELD.exr [N] [TILES]"
gimage=${1:?$usage}
field=${2:?$usage}
n=${3:-64}
tiles=${4:-16}
case $gimage in /*) ;; *) gimage=$(pwd)/$gimage ;; esac
case $field in /*) ;; *) field=$(pwd)/$field ;; esac
dir=${field%.exr}.bands
mkdir -p "$dir"

# The largest band has ceil(6n^2 / TILES) rows; its estimate sizes every task.
rows=$(((6 * n * n + tiles - 1) / tiles))
bytes=$("$gf_field" --dry-run --json --max-memory 1000000000 -n "$n" --rows "0:$rows" "$gimage" |
  sed -n 's/.*"memory_bytes": *\([0-9]*\).*/\1/p')
mem_mb=$((bytes / 1000000 * 5 / 4 + 64))

# Only the bands not already built (a rerun after a failure).
todo=""
bands=""
k=1
while [ "$k" -le "$tiles" ]; do
  [ -e "$dir/band-$k-of-$tiles.exr" ] || todo="$todo${todo:+,}$k"
  bands="$bands '$dir/band-$k-of-$tiles.exr'"
  k=$((k + 1))
done

wait_flag=""
[ "${WAIT:-0}" = 1 ] && wait_flag=--wait
# shellcheck disable=SC2086
common="--parsable ${PARTITION:+--partition=$PARTITION} ${SBATCH_FLAGS:-}"
depend=""
if [ -n "$todo" ]; then
  echo "slurm.sh: bands $todo of $tiles (n = $n), ${mem_mb} MB and ${CPUS:-1} cores each" >&2
  # shellcheck disable=SC2086
  array=$(sbatch $common $wait_flag --array="$todo" --job-name=gf-band \
    --cpus-per-task="${CPUS:-1}" --mem="${mem_mb}M" --output="$dir/band-%a.log" \
    "$0" --band "$gimage" "$dir" "$n" "$tiles") || {
    echo "slurm.sh: a band failed (logs: $dir/band-*.log); run slurm.sh again for the missing ones" >&2
    exit 1
  }
  # Waiting, the array has succeeded (and may be purged already); else the
  # merge waits for it.
  [ -n "$wait_flag" ] || depend="--dependency=afterok:${array%%;*}"
fi

# The merge streams the bands (a few chunks in memory) and names any band that
# is missing, duplicated, overlapping or from another build.
# shellcheck disable=SC2086
merge=$(sbatch $common $wait_flag $depend --job-name=gf-merge --cpus-per-task="${CPUS:-1}" \
  --mem=256M --output="$dir/merge.log" \
  --kill-on-invalid-dep=yes \
  --wrap="'$gf_field' -q -j \${SLURM_CPUS_PER_TASK:-1} --merge $bands -o '$field'") || {
  echo "slurm.sh: the merge failed: $(cat "$dir/merge.log" 2>/dev/null)" >&2
  exit 1
}
if [ -n "$wait_flag" ]; then
  echo "slurm.sh: merged $tiles bands into $field" >&2
else
  echo "slurm.sh: submitted ${array:-no bands} and the merge $merge into $field" >&2
fi
