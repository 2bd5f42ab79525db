#!/bin/sh
# bench/run-mesh.sh BUILD_DIR OUT_DIR: mesh reading speed, MB/s, of the
# direct OBJ and binary PLY readers (the strict scan builds the mesh in one
# pass) beside the reference read they replaced, OpenMesh's reader behind
# the same scan, timed in the same run (bench/bench_mesh.c). The meshes: a
# generated torus of 100,000 faces written by gf as OBJ (shortest round-trip
# decimals, as gf-param writes), as OBJ of float32 positions (9 digits, like
# most OBJ files) and as binary PLY, and the largest OBJ meshes in
# tests/data. Medians of REPEAT reads (processor seconds, the steadier figure
# on a shared machine). Leaves mesh.csv in OUT_DIR and the table on stdout.
#   GF_BENCH_REPEAT=9
set -eu
build=${1:-build}
out=${2:-$build/bench}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
bench="$build/bench/bench_mesh"
if [ ! -x "$bench" ]; then
  echo "run-mesh: $bench is not built (configure with -DGF_BUILD_BENCH=ON)" >&2
  exit 1
fi
work="$out/mesh"
mkdir -p "$work"
"$bench" --make "$work"
csv="$out/mesh.csv"
"$bench" -r "${GF_BENCH_REPEAT:-9}" "$work/torus-100k.obj" "$work/torus-100k-f32.obj" \
  "$work/torus-100k.ply" "$here/../tests/data/disk-mountain.obj" \
  "$here/../tests/data/closed-spot.obj" >"$csv"
echo "Mesh reading, $(nproc 2>/dev/null || echo '?') cores, load $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo '?'):"
echo "  direct: libgf's reader (one pass); reference: the same scan, then OpenMesh's reader"
awk -F, 'NR == 1 { printf "%-20s %9s %7s | %9s %8s | %9s %8s | %7s\n", "file", "bytes", "faces",
                     "direct s", "MB/s", "ref s", "MB/s", "speedup"; next }
         { printf "%-20s %9d %7d | %9.4f %8.1f | %9.4f %8.1f | %6.1fx\n", $1, $2, $3, $4, $5, $6,
                  $7, $8 }' "$csv"
echo "(goal: at least 200 MB/s for OBJ and binary PLY)"
echo "run-mesh: $csv"
