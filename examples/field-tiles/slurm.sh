#!/bin/sh
# Builds a geometry field as a Slurm array job (one band per task) and merges
# the bands in a job that starts when every band has succeeded.
#
#   sh slurm.sh GIMAGE.exr FIELD.exr [N] [TILES]
#
# GIMAGE.exr and the output folder must be on a file system every node sees.
# Each task needs about 1/TILES of the table's memory: gf-field prints the
# figure (`gf-field GIMAGE.exr -n N --rows 0:1 -o /dev/null` shows it for one
# row) and refuses a band above --max-memory.
set -eu
gimage=${1:?usage: slurm.sh GIMAGE.exr FIELD.exr [N] [TILES]}
field=${2:?usage: slurm.sh GIMAGE.exr FIELD.exr [N] [TILES]}
n=${3:-64}
tiles=${4:-16}
dir=$(dirname "$field")/$(basename "$field" .exr).bands
mkdir -p "$dir"

# The array: task K computes band K of TILES with every core of its node.
array=$(sbatch --parsable --array=1-"$tiles" --job-name=gf-field \
  --cpus-per-task="${CPUS:-8}" --output="$dir/band-%a.log" \
  --wrap="gf-field -q --n $n --tile \${SLURM_ARRAY_TASK_ID}/$tiles -j \${SLURM_CPUS_PER_TASK} \
          '$gimage' -o '$dir'/band-\${SLURM_ARRAY_TASK_ID}.exr")

# The merge: streams the bands (a few chunks in memory), byte-identical to a
# one-shot build.
sbatch --parsable --dependency=afterok:"$array" --job-name=gf-field-merge \
  --output="$dir/merge.log" \
  --wrap="gf-field -q --merge '$dir'/band-*.exr -o '$field'"
echo "submitted array $array ($tiles bands of n = $n) and its merge into $field"
