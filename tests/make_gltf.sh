#!/bin/bash
# Fixture for test_gltf and cmd_gltf: glTF files written by real writers from
# the test meshes, into folder $1. Debian's gltfpack (plain, quantized as it
# writes by default, quantized .gltf with an external .bin, and meshopt
# compressed with -c) and Draco's own draco_transcoder (from the plain .glb).
# Exits 77 (skipped) when a writer is missing; make test (CI) has both.
set -eu
out=$1
data=$2
mkdir -p "$out"
cd "$out"
for tool in gltfpack draco_transcoder; do
  command -v $tool >/dev/null || { echo "make_gltf: $tool is not installed" >&2; exit 77; }
done
cp "$data/genus-bob.obj" bob.obj
cp "$data/disk-mountain.obj" mountain.obj
gltfpack -i bob.obj -o bob-noq.glb -noq >/dev/null
gltfpack -i bob.obj -o bob-q.glb >/dev/null
gltfpack -i bob.obj -o bob-q.gltf >/dev/null
gltfpack -i bob.obj -o bob-c.glb -c >/dev/null
gltfpack -i mountain.obj -o mountain-q.glb >/dev/null
draco_transcoder -i bob-noq.glb -o bob-draco.glb >/dev/null
for f in bob-noq.glb bob-q.glb bob-q.gltf bob-q.bin bob-c.glb mountain-q.glb bob-draco.glb; do
  [ -s "$f" ] || { echo "make_gltf: $f was not written" >&2; exit 1; }
done
