#!/bin/sh
# bench/run-field.sh BUILD_DIR OUT_DIR: gf-field's speed. Method: every
# (image, n) field is built REPEAT times (default 3) and the median of the
# BVH and tracing seconds is reported (compute = both), with the median
# million rays per second (segments traced over tracing seconds); the file is
# then written REPEAT times in RLE (the default; median) and once in ZIP.
# Images: 257 x 257 geometry images of the repository's meshes, tests/data (through gf-param and
# gf-gimage, when they are built) and a synthetic bumpy sphere and torus; and
# the brute-force reference (every segment against every triangle) beside the
# BVH on a 33 x 33 sphere, n = 8, with the bit-for-bit check. The bar:
# Embree 3.13 (robust, 2 threads) casts these chords at 10-11 M rays/s on a
# quiet 2-core machine; bench/run-table1.sh measures it in the same run
# (bench/bench_embree.c). Leaves field.csv and field.png (rays per second
# and seconds against n) in OUT_DIR and a table on stdout.
#   GF_FIELD_NS=16,24,32  GF_BENCH_REPEAT=3  GF_BENCH_THREADS=0 (all cores)  GF_BENCH_REPLOT=0
set -eu
build=${1:-build}
out=${2:-$build/bench}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
bin="$build/bench/bench_field"
if [ ! -x "$bin" ]; then
  echo "run-field: $bin is not built (configure with -DGF_BUILD_BENCH=ON)" >&2
  exit 1
fi
ns=${GF_FIELD_NS:-16,24,32}
repeat=${GF_BENCH_REPEAT:-3}
threads=${GF_BENCH_THREADS:-0}
# The repository's meshes (tests/data); GF_BENCH_MESHES=DIR reads others.
meshdir=${GF_BENCH_MESHES:-$here/../tests/data}

# GF_BENCH_REPLOT=1: only redraw the table and plot from an existing field.csv.
if [ "${GF_BENCH_REPLOT:-0}" = 1 ] && [ -s "$out/field.csv" ]; then
  :
else
images=""
if [ -x "$build/tools/gf-param" ] && [ -x "$build/tools/gf-gimage" ] && [ -d "$meshdir" ]; then
  for name in closed-spot genus-bob disk-mountain; do
    src=$(ls "$meshdir/$name".* 2>/dev/null | grep -v LICENSE | head -n 1 || true)
    [ -n "$src" ] || continue
    uv="$out/field-$name.uv.obj"
    gi="$out/field-$name.gimage.exr"
    if "$build/tools/gf-param" -q "$src" -o "$uv" 2>"$out/field-$name.log" &&
       "$build/tools/gf-gimage" -q --no-error --size 257 "$uv" -o "$gi" 2>>"$out/field-$name.log"; then
      images="$images $gi"
    else
      echo "run-field: no geometry image of $name: $(head -n 1 "$out/field-$name.log")" >&2
    fi
  done
else
  echo "run-field: no gf-param/gf-gimage in $build/tools (or no meshes in $meshdir): synthetic images only" >&2
fi

# shellcheck disable=SC2086
"$bin" -r "$repeat" -j "$threads" -n "$ns" $images >"$out/field.csv"
# The synthetic images too, when real ones were given.
if [ -n "$images" ]; then
  "$bin" -r "$repeat" -j "$threads" -n "$ns" | awk 'NR > 1 && $0 !~ /reference/' >>"$out/field.csv"
fi
fi

echo "gf-field: median of $repeat runs, $(nproc 2>/dev/null || echo '?') cores, threads=$threads (0: all);" \
  "bar: Embree 3.13 robust on 2 threads, 10-11 M rays/s"
awk -F, 'NR == 1 { printf "%-24s %7s %3s %2s %-5s %9s %8s %8s %8s %8s %8s %8s %7s %7s %7s %7s %s\n",
                     "mesh", "tris", "n", "j", "meth", "traced", "culled", "bvh_s", "trace_s",
                     "cpu/j_s", "comp_s", "Mray/s", "rle_s", "rle_MB", "zip_s", "zip_MB", "equal"; next }
         { printf "%-24s %7d %3d %2d %-5s %9d %8d %8.4f %8.4f %8.4f %8.4f %8.2f %7.3f %7.1f %7.3f %7.1f %s\n",
                  $1, $2, $3, $4, $5, $7, $8, $9, $10, $18, $11, $12, $13, $14, $15, $16, $17 }' "$out/field.csv"
echo "(cpu/j_s: the tracing threads' processor time over their number, what idle cores give on a shared machine)"

if command -v gnuplot >/dev/null 2>&1; then
  plots=""
  plots_s=""
  k=1
  for m in $(awk -F, 'NR > 1 && $5 == "bvh" && $1 !~ /reference/ { print $1 }' "$out/field.csv" | uniq); do
    awk -F, -v m="$m" 'NR > 1 && $1 == m && $5 == "bvh" { print $3, $12, $11, ($18 > 0 ? $7 / $18 / 1e6 : 0), $18 + $9 }' \
      "$out/field.csv" >"$out/field-$m.dat"
    plots="$plots${plots:+, }'$out/field-$m.dat' using 1:2 with linespoints lc $k title '$m', '$out/field-$m.dat' using 1:4 with linespoints lc $k dashtype 2 notitle"
    plots_s="$plots_s${plots_s:+, }'$out/field-$m.dat' using 1:3 with linespoints lc $k title '$m', '$out/field-$m.dat' using 1:5 with linespoints lc $k dashtype 2 notitle"
    k=$((k + 1))
  done
  gnuplot <<GP || echo "run-field: gnuplot failed" >&2
set terminal pngcairo size 1200,500 noenhanced
set output '$out/field.png'
set multiplot layout 1,2 title 'gf-field: 257x257 geometry images, median of $repeat runs (solid: wall clock; dashed: processor time per thread)'
set xlabel 'n (samples per face side)'
set ylabel 'million rays per second'
set yrange [0:*]
set key bottom right
f(x) = 10.5
plot $plots, f(x) with lines dashtype 2 title 'Embree 3.13, 2 threads'
set ylabel 'seconds of computing (BVH + tracing)'
set logscale y
set key top left
plot $plots_s
unset multiplot
GP
  [ -s "$out/field.png" ] && echo "run-field: $out/field.csv, $out/field.png"
else
  echo "run-field: no gnuplot: $out/field.csv only" >&2
fi
