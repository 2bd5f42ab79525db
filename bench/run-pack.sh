#!/bin/sh
# The runtime lookup's run time against its error (bench/bench_pack.c): for
# the repository's closed meshes (tests/data: closed-spot, genus-bob), n in {8, 12, 16, 24, 32} x each lookup mode, on
# random chords of the box and on reflection rays off a mirror ball, against
# exact ray casting on the original mesh and on the geometry image's mesh.
# Method: one thread; each timing is the median of 5 runs over 20000 rays.
# Leaves pack.csv and pack-error-time.png (error against time and bytes) in OUT_DIR
# and the table on stdout.
#   sh bench/run-pack.sh BUILD_DIR OUT_DIR [extra bench_pack options]
set -eu
build=${1:-build}
out=${2:-$build/bench}
shift 2 2>/dev/null || shift $#
mkdir -p "$out"
exe="$build/bench/bench_pack"
if [ ! -x "$exe" ]; then
  echo "run-pack: $exe is not built (configure with -DGF_BUILD_BENCH=ON)" >&2
  exit 1
fi
"$exe" "$out/pack.csv" "$@"

# At n = 24 with refine, the goal: >= 99.5 % agreement and a median error
# <= 1e-4 of the diagonal against the geometry image's mesh.
awk -F, 'NR > 1 && $3 == 24 && $4 == "refine" {
  ok = (100 - $6 >= 99.5 && $7 <= 1e-4) ? "meets" : "misses";
  printf "goal n=24 refine %s %s: agreement %.3f%%, median %.2e -> %s the goal\n", $1, $2, 100 - $6, $7, ok
}' "$out/pack.csv"

if command -v gnuplot >/dev/null 2>&1; then
  for set in chords mirror; do
    for mode in nearest linear refine; do
      awk -F, -v s=$set -v m=$mode 'NR > 1 && $2 == s && $4 == m { print $12, $7, $13, $3 }' \
        "$out/pack.csv" >"$out/pack-$set-$mode.dat"
    done
  done
  gnuplot <<GP
set terminal png size 1200,500
set output "$out/pack-error-time.png"
set multiplot layout 1,2 title "gf runtime lookup: median position error (vs geometry-image mesh) against time and memory, all meshes and n"
set logscale xy
set grid
set key top right
set xlabel "ns per query (one thread)"
set ylabel "median error / diagonal"
plot "$out/pack-chords-nearest.dat" u 1:2 w p pt 7 t "nearest (chords)", \
     "$out/pack-chords-linear.dat" u 1:2 w p pt 5 t "linear (chords)", \
     "$out/pack-chords-refine.dat" u 1:2 w p pt 9 t "refine (chords)", \
     "$out/pack-mirror-refine.dat" u 1:2 w p pt 11 t "refine (mirror)"
set xlabel ".gfp bytes"
plot "$out/pack-chords-nearest.dat" u 3:2 w p pt 7 t "nearest", \
     "$out/pack-chords-linear.dat" u 3:2 w p pt 5 t "linear", \
     "$out/pack-chords-refine.dat" u 3:2 w p pt 9 t "refine"
unset multiplot
GP
  echo "run-pack: $out/pack.csv, $out/pack-error-time.png"
else
  echo "run-pack: gnuplot not found (apt-get install gnuplot-nox): no plot" >&2
fi
