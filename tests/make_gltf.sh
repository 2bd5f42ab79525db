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
# A textured disk on the unit square (uv = xy, positions exact in float32)
# with a 16 x 8 PNG that tells up from down and left from right, as an OBJ
# with its MTL, and as gltfpack writes it: the PNG inside a .glb, and beside
# a .gltf.
python3 - <<'PY'
import struct, zlib, math
w, h = 16, 8
rows = b''.join(b'\0' + bytes(v for x in range(w) for v in (16 * x, 32 * y, 255 - 8 * x - 16 * y))
                for y in range(h))
def chunk(t, d):
    return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
open('tex.png', 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
                          + chunk(b'IDAT', zlib.compress(rows)) + chunk(b'IEND', b''))
open('tex.mtl', 'w').write('newmtl m\nKd 1 1 1\nmap_Kd tex.png\n')
n = 8
with open('tex.obj', 'w') as o:
    o.write('mtllib tex.mtl\nusemtl m\n')
    for j in range(n + 1):
        for i in range(n + 1):
            o.write('v %r %r %r\n' % (i / n, j / n, round(8 * math.sin(i + 2 * j)) / 64))
    for j in range(n + 1):
        for i in range(n + 1):
            o.write('vt %r %r\n' % (i / n, j / n))
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i + 1
            b, c, d = a + 1, a + n + 2, a + n + 1
            o.write('f %d/%d %d/%d %d/%d\nf %d/%d %d/%d %d/%d\n' % (a, a, b, b, c, c, a, a, c, c, d, d))
PY
gltfpack -i tex.obj -o tex.glb -noq >/dev/null
gltfpack -i tex.obj -o tex.gltf -noq >/dev/null
for f in bob-noq.glb bob-q.glb bob-q.gltf bob-q.bin bob-c.glb mountain-q.glb bob-draco.glb tex.glb tex.gltf tex.png; do
  [ -s "$f" ] || { echo "make_gltf: $f was not written" >&2; exit 1; }
done
