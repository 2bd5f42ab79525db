#!/bin/sh
# An asset farm: many meshes to .gfp files (gf-param, gf-gimage, gf-field,
# gf-pack) as a Slurm array job, one mesh per task.
#
#   sh farm.sh MESHES.txt OUT
#
# MESHES.txt lists one mesh file per line (.obj, .off, .ply, .stl or .drc;
# every base name once); task K builds the mesh on line K into OUT/NAME.gfp
# with the rules of examples/Makefile, so the files are byte-identical to
#   make -f examples/Makefile -j8 MESH_DIR=... MESHES="a b c" OUT=OUT
# on one machine. Stage options come from the environment, as make reads them:
# GIMAGE_SIZE, FIELD_N, PARAM_FLAGS, PACK_FLAGS; GF_BIN is the folder of the
# gf commands (else PATH). MESHES.txt, the meshes and OUT must be on a file
# system every node sees.
#
# Every gf command writes atomically and make keeps finished stages, so a task
# killed at any moment leaves no file that looks finished; run farm.sh again
# and only the meshes without a .gfp are submitted (each resumes at its first
# missing stage). WAIT=1 waits for the array (sbatch --wait) and fails if a
# task failed. CPUS: cores per task (default 1); MEM: megabytes per task
# (default: the field table, (6 FIELD_N^2)^2 x 8 bytes, plus a quarter and
# 128 MB); MAKEFILE: the rules (default ../Makefile beside this script);
# PARTITION, SBATCH_FLAGS.
#
# Slurm runs this same file for each task as
#   sbatch --array=1-COUNT farm.sh --task MESHES.txt OUT MAKEFILE
set -eu

if [ "${1:-}" = --task ]; then
  list=$2 out=$3 rules=$4
  k=${SLURM_ARRAY_TASK_ID:?--task runs as a task of a Slurm array (sbatch --array)}
  mesh=$(sed -n "${k}p" "$list")
  name=$(basename "$mesh")
  name=${name%.*}
  exec make -s -f "$rules" MESH_DIR="$(dirname "$mesh")" MESHES="$name" OUT="$out" \
    "$out/$name.gfp"
fi

usage="usage: farm.sh MESHES.txt OUT"
list=${1:?$usage}
out=${2:?$usage}
here=$(cd "$(dirname "$0")" && pwd)
rules=${MAKEFILE:-$here/../Makefile}
case $list in /*) ;; *) list=$(pwd)/$list ;; esac
case $out in /*) ;; *) out=$(pwd)/$out ;; esac
case $rules in /*) ;; *) rules=$(pwd)/$rules ;; esac
[ -f "$rules" ] || { echo "farm.sh: $rules: no such Makefile (set MAKEFILE)" >&2; exit 1; }
if [ -n "${GF_BIN:-}" ]; then GF_BIN=$(cd "$GF_BIN" && pwd); export GF_BIN; fi
mkdir -p "$out/logs"

# Every mesh once by base name (the outputs are OUT/NAME.*), every path absolute.
dups=$(sed 's|.*/||; s|\.[^.]*$||' "$list" | sort | uniq -d)
[ -z "$dups" ] || { echo "farm.sh: $list: base names listed twice: $dups" >&2; exit 1; }
while IFS= read -r mesh; do
  case $mesh in /*) ;; *) echo "farm.sh: $list: '$mesh' is not an absolute path" >&2; exit 1 ;; esac
  [ -f "$mesh" ] || { echo "farm.sh: $list: $mesh: no such file" >&2; exit 1; }
done <"$list"

# The tasks still to run: the lines whose mesh has no .gfp yet.
todo=$(awk -v out="$out" '{ n = $0; sub(/.*\//, "", n); sub(/\.[^.]*$/, "", n);
  if (system("test -e \"" out "/" n ".gfp\"") != 0) printf "%s%d", (c++ ? "," : ""), NR }' "$list")
if [ -z "$todo" ]; then
  echo "farm.sh: every mesh of $list has its .gfp in $out" >&2
  exit 0
fi

n=${FIELD_N:-24}
mem=${MEM:-$(((6 * n * n) * (6 * n * n) * 8 / 1000000 * 5 / 4 + 128))}
wait_flag=""
[ "${WAIT:-0}" = 1 ] && wait_flag=--wait
echo "farm.sh: meshes $todo of $list, ${mem} MB and ${CPUS:-1} cores each" >&2
# shellcheck disable=SC2086
job=$(sbatch --parsable $wait_flag ${PARTITION:+--partition=$PARTITION} ${SBATCH_FLAGS:-} \
  --array="$todo" --job-name=gf-farm --cpus-per-task="${CPUS:-1}" --mem="${mem}M" \
  --output="$out/logs/task-%a.log" "$0" --task "$list" "$out" "$rules") || {
  echo "farm.sh: a task failed (logs: $out/logs/); run farm.sh again for the missing ones" >&2
  exit 1
}
if [ -n "$wait_flag" ]; then
  echo "farm.sh: array ${job%%;*} done: every mesh has its .gfp in $out" >&2
else
  echo "farm.sh: submitted array ${job%%;*} into $out" >&2
fi
