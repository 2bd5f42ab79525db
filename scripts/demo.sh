#!/bin/sh
# make demo: the whole pipeline on a bundled mesh, results in BUILD/demo/.
# Each stage runs when its command exists in this build.
set -eu
build=${1:-build}
bin="$build/tools"
out="$build/demo"
mesh=tests/data/closed-spot.obj
mkdir -p "$out"
run() { echo "+ $*" >&2; "$@"; }
run "$bin/gf-inspect" "$mesh" | tee "$out/inspect.txt"
run "$bin/gf-inspect" --json "$mesh" >"$out/inspect.json"
if [ -x "$bin/gf-param" ]; then
  run "$bin/gf-param" "$mesh" -o "$out/spot-uv.obj" --json >"$out/param.json"
fi
if [ -x "$bin/gf-gimage" ] && [ -f "$out/spot-uv.obj" ]; then
  run "$bin/gf-gimage" "$out/spot-uv.obj" -o "$out/spot.exr" --json >"$out/gimage.json"
  run "$bin/gf-inspect" --png "$out/spot-normals.png" --channel N "$out/spot.exr" || true
fi
if [ -x "$bin/gf-field" ] && [ -f "$out/spot.exr" ]; then
  run "$bin/gf-field" "$out/spot.exr" -o "$out/spot-field.exr" --json >"$out/field.json"
fi
if [ -x "$bin/gf-pack" ] && [ -f "$out/spot-field.exr" ]; then
  run "$bin/gf-pack" "$out/spot.exr" "$out/spot-field.exr" -o "$out/spot.gfp"
fi
# The floor the cows stand on: a small geometry image and field of its own.
floor=examples/meshes/floor.obj
if [ -x "$bin/gf-pack" ] && [ -f "$out/spot.gfp" ]; then
  run "$bin/gf-param" -q "$floor" -o "$out/floor-uv.obj"
  run "$bin/gf-gimage" -q --size 33 "$out/floor-uv.obj" -o "$out/floor.exr"
  run "$bin/gf-field" -q --n 12 "$out/floor.exr" -o "$out/floor-field.exr"
  run "$bin/gf-pack" -q "$out/floor.exr" "$out/floor-field.exr" -o "$out/floor.gfp"
fi
# The geometry-field render and the exact reference, 4 samples a pixel
# (docs/demo-view.png and docs/demo-reference.png are these two).
if [ -x "$bin/gf-view" ] && [ -f "$out/floor.gfp" ]; then
  run "$bin/gf-view" examples/demo.scene --assets "$out" --snapshot "$out/view.png" --size 512x512 --samples 4
  run "$bin/gf-view" examples/demo.scene --assets "$out" --reference --snapshot "$out/reference.png" --size 512x512 --samples 4
  run "$bin/gf-view" examples/demo.scene --assets "$out" --compare --size 256x256 --samples 4
fi
echo "demo: results in $out:" >&2
ls -l "$out" >&2
