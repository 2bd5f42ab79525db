#!/bin/sh
# gf-view: frames per second against image error as the field's n, the lookup
# mode and the depth vary, and what refraction and self-reflection cost.
#
# Objects: the example scenes' meshes through the whole pipeline (257x257
# geometry images, 33x33 for the floor; one field per n). Each configuration
# is one gf-view --compare run at SIZE x SIZE: FRAMES frames drawn headless
# (EGL: the GPU when there is one, else Mesa's llvmpipe), the frame time is
# the median of the FRAMES - 1 frames after the first (which also compiles
# the shaders), each timed from the first draw call to glFinish; the PSNR is
# that of the GL image against the exact CPU reference of the same scene and
# camera (8-bit RGB), over all pixels and over the reflection pixels, against
# the original meshes and, for the n x lookup sweep, against the geometry
# images' own meshes (the lookup's error alone).
#
# Sweeps: n x lookup on heads-ball (depth 2); depth 0-4 x nearest/refine on
# two-balls (n = 24, or the largest n below it); then what refraction and
# self-reflection cost: glass-ball against the same scene with the glass
# made a mirror, concave-bowl against it without self (frame time ratios).
#
#   sh bench/run-view.sh BUILD_DIR OUT_DIR
#   VIEW_NS="8 16 24" VIEW_SIZE=512 VIEW_FRAMES=5 VIEW_GIMAGE=257 (the defaults)
#   GF_VIEW_EGL=surfaceless forces llvmpipe on a machine with a GPU.
# Leaves view.csv and view-fps-psnr.png in OUT_DIR, the table on stdout.
set -eu
build=${1:-build}
out=${2:-$build/bench}
mkdir -p "$out"
here=$(cd "$(dirname "$0")" && pwd)
src=$(cd "$here/.." && pwd)
bin=$(cd "$build/tools" && pwd)
ns=${VIEW_NS:-8 16 24}
size=${VIEW_SIZE:-512}
frames=${VIEW_FRAMES:-5}
gimage=${VIEW_GIMAGE:-257}
# The n of the depth and cost runs: 24, or the largest of VIEW_NS below it.
nd=$(echo $ns | awk '{ m = $1; for (i = 1; i <= NF; i++) if ($i <= 24 && $i > m) m = $i; print m }')
work="$out/view-objects"
mkdir -p "$work"
for t in gf-param gf-gimage gf-field gf-pack gf-view; do
  [ -x "$bin/$t" ] || { echo "run-view: $bin/$t is not built" >&2; exit 1; }
done

mesh_of() {
  case $1 in
  spot) echo "$src/tests/data/closed-spot.obj" ;;
  bob) echo "$src/tests/data/genus-bob.obj" ;;
  devil) echo "$src/tests/data/disk-mannequin-devil.off" ;;
  *) echo "$src/examples/meshes/$1.obj" ;;
  esac
}
objects="ball spot bob devil floor bowl"
for o in $objects; do
  [ -s "$work/$o.exr" ] && continue
  gsize=$gimage
  [ $o = floor ] && gsize=33
  "$bin/gf-param" -q "$(mesh_of $o)" -o "$work/$o.uv.obj"
  "$bin/gf-gimage" -q --size $gsize "$work/$o.uv.obj" -o "$work/$o.exr"
done
for n in $ns; do
  mkdir -p "$work/n$n"
  for o in $objects; do
    [ -s "$work/n$n/$o.gfp" ] && continue
    "$bin/gf-field" -q --n $n "$work/$o.exr" -o "$work/n$n/$o.field.exr"
    "$bin/gf-pack" -q "$work/$o.exr" "$work/n$n/$o.field.exr" -o "$work/n$n/$o.gfp"
    rm -f "$work/n$n/$o.field.exr"
  done
done

# Scene variants live in OUT_DIR; their mesh paths are made absolute.
variant() { # scene name, variant name, sed expression
  sed -e "s|mesh \.\./|mesh $src/examples/|" -e "$3" "$src/examples/scenes/$1.scene" >"$out/view-$2.scene"
}
for s in heads-ball two-balls glass-ball concave-bowl; do variant $s $s 's/^$//'; done
variant glass-ball glass-as-mirror 's/^material glass glass .*/material glass diffuse 0.9 0.9 0.92 mirror 0.85/'
variant concave-bowl bowl-no-self 's/ self$//'

csv="$out/view.csv"
echo "scene,n,lookup,depth,size,frame_ms,fps,psnr,psnr_reflection,psnr_reflection_gimage,gpu_bytes,frame_cpu_ms,renderer" >"$csv"
field() { python3 -c 'import json,sys; v=json.load(open(sys.argv[1])).get(sys.argv[2]); print("" if v is None else v)' "$1" "$2"; }
run() { # scene n lookup depth [gimage: also against the geometry images' meshes]
  j="$out/view-run.json"
  g="$out/view-run-gimage.json"
  "$bin/gf-view" "$out/view-$1.scene" --assets "$work/n$2" --lookup $3 --depth $4 \
    --size ${size}x$size --frames $frames --compare --json -q >"$j"
  echo '{}' >"$g"
  if [ "${5:-}" = gimage ]; then
    "$bin/gf-view" "$out/view-$1.scene" --assets "$work/n$2" --lookup $3 --depth $4 \
      --size ${size}x$size --compare --reference-gimage --json -q >"$g"
  fi
  # The renderer's name holds commas: last, quoted, and never split by the awk below.
  printf '%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,"%s"\n' "$1" "$2" "$3" "$4" "$size" \
    "$(field "$j" frame_ms)" "$(field "$j" fps)" "$(field "$j" psnr)" \
    "$(field "$j" psnr_reflection)" "$(field "$g" psnr_reflection)" "$(field "$j" gpu_bytes)" \
    "$(field "$j" frame_cpu_ms)" "$(field "$j" renderer)" >>"$csv"
  renderer=$(field "$j" renderer)
}
renderer=
# n x lookup, depth 2, on the heads around a mirror ball.
for n in $ns; do
  for m in nearest linear refine; do run heads-ball $n $m 2 gimage; done
done
# Depth, at n = 24 (nd), on the two balls that reflect each other.
for d in 0 1 2 3 4; do
  for m in nearest refine; do run two-balls $nd $m $d; done
done
# What refraction and self-reflection cost (n = nd, refine).
run glass-ball $nd refine 4
run glass-as-mirror $nd refine 4
run concave-bowl $nd refine 3
run bowl-no-self $nd refine 3
rm -f "$out/view-run.json" "$out/view-run-gimage.json"
echo "method: ${size}x$size; frame time = median of the $((frames - 1)) frames after the first of $frames"
echo "(each from the first draw call to glFinish); PSNR of 8-bit RGB against the exact CPU reference"
echo "of the original meshes (psnr: all pixels, refl: the reflection pixels; refl/gimg: against the"
echo "geometry images' meshes, the lookup's error alone); cpu ms: the median of the process's CPU"
echo "time per frame (with llvmpipe the frame's cost on a loaded machine); MB: the scene's GL memory"

awk -F, 'NR == 1 { printf "%-16s %3s %-8s %5s %9s %9s %8s %8s %10s %10s %9s\n", "scene", "n", "lookup",
  "depth", "frame ms", "cpu ms", "fps", "psnr", "refl psnr", "refl/gimg", "MB"; next }
{ printf "%-16s %3s %-8s %5s %9.1f %9.1f %8.2f %8.2f %10.2f %10s %9.1f\n", $1, $2, $3, $4, $6, $12, $7,
  $8, $9, $10 == "" ? "-" : sprintf("%.2f", $10), $11 / 1e6 }' "$csv"
echo "renderer: $renderer"
# The cost of refraction and self-reflection: frame time ratios.
awk -F, '$1 == "glass-ball" { g = $6; gc = $12 } $1 == "glass-as-mirror" { gm = $6; gmc = $12 }
  $1 == "concave-bowl" { b = $6; bc = $12 } $1 == "bowl-no-self" { bn = $6; bnc = $12 }
  END {
    if (gm > 0 && gmc > 0)
      printf "cost of refraction: glass-ball %.1f ms (cpu %.1f) vs the ball as a mirror %.1f ms (cpu %.1f): x%.2f (cpu x%.2f)\n", g, gc, gm, gmc, g / gm, gc / gmc
    if (bn > 0 && bnc > 0)
      printf "cost of self-reflection: concave-bowl %.1f ms (cpu %.1f) vs without self %.1f ms (cpu %.1f): x%.2f (cpu x%.2f)\n", b, bc, bn, bnc, b / bn, bc / bnc
  }' "$csv"

if command -v gnuplot >/dev/null 2>&1; then
  for m in nearest linear refine; do
    awk -F, -v m=$m 'NR > 1 && $1 == "heads-ball" && $3 == m { print $7, $9, $10, $2 }' "$csv" >"$out/view-$m.dat"
  done
  for m in nearest refine; do
    awk -F, -v m=$m 'NR > 1 && $1 == "two-balls" && $3 == m { print $4, $7, $9 }' "$csv" >"$out/view-depth-$m.dat"
  done
  gnuplot <<GP
set terminal png size 1200,500
set output "$out/view-fps-psnr.png"
set multiplot layout 1,2 title "gf-view at ${size}x${size}: frames per second against PSNR of the reflection pixels (vs exact ray tracing)"
set grid
set key bottom left
set logscale y
set xlabel "PSNR of the reflection pixels (dB), heads around a mirror ball, depth 2; labels: n"
set ylabel "frames per second"
plot "$out/view-nearest.dat" u 2:1 w lp pt 7 t "nearest (original meshes)", \
     "$out/view-linear.dat" u 2:1 w lp pt 5 t "linear", \
     "$out/view-refine.dat" u 2:1 w lp pt 9 t "refine", \
     "$out/view-refine.dat" u 3:1 w lp pt 8 dt 2 t "refine (vs geometry-image meshes)", \
     "$out/view-refine.dat" u 2:1:4 w labels offset 0,1 notitle
set xlabel "depth (two mirror balls, n = $nd)"
unset logscale y
set ylabel "frames per second"
set y2label "PSNR of the reflection pixels (dB)"
set y2tics
plot "$out/view-depth-nearest.dat" u 1:2 w lp pt 7 t "fps, nearest", \
     "$out/view-depth-refine.dat" u 1:2 w lp pt 9 t "fps, refine", \
     "$out/view-depth-nearest.dat" u 1:3 axes x1y2 w lp dt 2 pt 7 t "PSNR, nearest", \
     "$out/view-depth-refine.dat" u 1:3 axes x1y2 w lp dt 2 pt 9 t "PSNR, refine"
unset multiplot
GP
  rm -f "$out"/view-*.dat
  echo "run-view: $csv, $out/view-fps-psnr.png"
else
  echo "run-view: gnuplot not found (apt-get install gnuplot-nox): no plot" >&2
fi
