#!/bin/sh
# bench/run-gimage.sh BUILD_DIR OUT_DIR: geometry-image resampling, time and
# error against N (33 ... 1025). Method: each (mesh, N) is resampled REPEAT
# times (default 5) and the median time is reported; the error (two-sided
# Hausdorff and RMS against the mesh, fractions of its bounding-box diagonal)
# is measured once, since it is deterministic. Meshes: synthetic
# parameterized ones (torus at 2K, 20K, 100K faces, octahedral sphere at
# 100K), and the repository's meshes (tests/data) when BUILD_DIR has gf-param to parameterize
# them. Leaves gimage.csv and gimage.png (error against time and against N)
# in OUT_DIR and a table on stdout.
#   GF_GIMAGE_SIZES=33,65,129,257,513,1025  GF_BENCH_REPEAT=5  GF_BENCH_THREADS=0
set -eu
build=${1:-build}
out=${2:-$build/bench}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
bin="$build/bench/bench_gimage"
if [ ! -x "$bin" ]; then
  echo "run-gimage: $bin is not built (configure with -DGF_BUILD_BENCH=ON)" >&2
  exit 1
fi
sizes=${GF_GIMAGE_SIZES:-33,65,129,257,513,1025}
repeat=${GF_BENCH_REPEAT:-5}
threads=${GF_BENCH_THREADS:-0}
# The repository's meshes (tests/data); GF_BENCH_MESHES=DIR reads others.
meshdir=${GF_BENCH_MESHES:-$here/../tests/data}

meshes=""
if [ -x "$build/tools/gf-param" ] && [ -d "$meshdir" ]; then
  for name in disk-mountain disk-mannequin-devil closed-spot genus-bob holes-face-mask; do
    src=$(ls "$meshdir/$name".* 2>/dev/null | grep -v LICENSE | head -n 1 || true)
    [ -n "$src" ] || continue
    mkdir -p "$out/gimage-uv"
    uv="$out/gimage-uv/$name.uv.obj"
    if "$build/tools/gf-param" -q "$src" -o "$uv" 2>"$out/gimage-uv/$name.param.txt"; then
      meshes="$meshes $uv"
    else
      echo "run-gimage: gf-param failed on $name: $(head -n 1 "$out/gimage-uv/$name.param.txt")" >&2
    fi
  done
else
  echo "run-gimage: no gf-param in $build/tools (or no meshes in $meshdir): synthetic meshes only" >&2
fi

# shellcheck disable=SC2086
"$bin" -r "$repeat" -j "$threads" -s "$sizes" $meshes >"$out/gimage.csv"

echo "gf-gimage: median of $repeat runs, $(nproc 2>/dev/null || echo '?') cores, threads=$threads (0: all)"
awk -F, 'NR == 1 { printf "%-22s %7s %6s %10s %9s %11s %11s %7s %8s\n", "mesh", "faces", "N",
                     "seconds", "error_s", "hausdorff", "rms", "psnr", "normal" ; next }
         { printf "%-22s %7d %6d %10.4f %9.2f %11.4g %11.4g %7.1f %8.3f\n", $1, $2, $3, $4, $5, $6, $7, $8, $9 }' \
  "$out/gimage.csv"

if command -v gnuplot >/dev/null 2>&1; then
  plots=""
  plots_n=""
  for m in $(awk -F, 'NR > 1 { print $1 }' "$out/gimage.csv" | uniq); do
    awk -F, -v m="$m" 'NR > 1 && $1 == m { print $3, $4, $6, $7 }' "$out/gimage.csv" >"$out/gimage-$m.dat"
    plots="$plots${plots:+, }'$out/gimage-$m.dat' using 2:3 with linespoints title '$m'"
    plots_n="$plots_n${plots_n:+, }'$out/gimage-$m.dat' using 1:3 with linespoints title '$m'"
  done
  gnuplot <<EOF
set terminal pngcairo size 1500,600 noenhanced font ',10'
set output '$out/gimage.png'
set multiplot layout 1,2 title 'gf-gimage: Hausdorff error (fraction of the bbox diagonal), N = $sizes'
set logscale xy
set format y '%g'
set grid
set xlabel 'resampling time (s, median)'
set ylabel 'two-sided Hausdorff distance'
unset key
plot $plots
set key outside right top
set xlabel 'N'
plot $plots_n
unset multiplot
EOF
  rm -f "$out"/gimage-*.dat
  echo "run-gimage: $out/gimage.csv, $out/gimage.png"
else
  echo "run-gimage: gnuplot not found (apt-get install gnuplot-nox): no plot" >&2
  echo "run-gimage: $out/gimage.csv"
fi
