#!/usr/bin/env python3
"""make_exr.py KIND OUT [W H]: writes a small uncompressed scanline OpenEXR
image for gf-view's environment maps and textures (formats/scene.md), with
no library: the format's header, offset table and NONE-compressed chunks.

KIND:
  studio   a lat-long studio: dark floor, grey walls, bright soft boxes
           (HDR values up to 6); examples/scenes/studio.exr is `studio 128 64`
  gradient a smooth lat-long test map (colour varies with both angles)
  tiles    a tile texture: square terracotta tiles with light grout
  gimage   a file of the wrong kind: channels P.X P.Y P.Z, no R G B
  huge     a header that claims 100000 x 100000 pixels (and holds none)
"""
import math
import struct
import sys


def attr(name, kind, data):
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(data)) + data


def half(v):
    return struct.pack("<e", max(-65504.0, min(65504.0, v)))


def write(path, w, h, channels, window=None):
    """channels: {name: f(x, y) -> float}, HALF; window: the data window's
    (xmax, ymax) when it should differ from the pixels written."""
    names = sorted(channels)
    chl = b"".join(n.encode() + b"\0" + struct.pack("<iB3xii", 1, 0, 1, 1) for n in names) + b"\0"
    xmax, ymax = window if window else (w - 1, h - 1)
    box = struct.pack("<iiii", 0, 0, xmax, ymax)
    header = (b"\x76\x2f\x31\x01" + struct.pack("<i", 2) + attr("channels", "chlist", chl) +
              attr("compression", "compression", b"\0") + attr("dataWindow", "box2i", box) +
              attr("displayWindow", "box2i", box) + attr("lineOrder", "lineOrder", b"\0") +
              attr("pixelAspectRatio", "float", struct.pack("<f", 1.0)) +
              attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0)) +
              attr("screenWindowWidth", "float", struct.pack("<f", 1.0)) + b"\0")
    rows = []
    for y in range(h):
        data = b"".join(b"".join(half(channels[n](x, y)) for x in range(w)) for n in names)
        rows.append(struct.pack("<ii", y, len(data)) + data)
    # A header that claims more rows than written (huge) gets a table for
    # the rows written only: readers must refuse it from the header.
    table_end = len(header) + 8 * len(rows)
    offsets, at = [], table_end
    for r in rows:
        offsets.append(at)
        at += len(r)
    with open(path, "wb") as f:
        f.write(header + b"".join(struct.pack("<Q", o) for o in offsets) + b"".join(rows))


def studio(w, h):
    def rgb(x, y):
        lon = (x + 0.5) / w * 2 * math.pi - math.pi  # 0 looks along -z
        lat = math.pi / 2 - (y + 0.5) / h * math.pi  # +pi/2 up
        if lat < 0:  # a dark floor, lighter towards the horizon
            k = min(1.0, -lat * 3)
            c = [0.22 - 0.16 * k, 0.21 - 0.155 * k, 0.2 - 0.15 * k]
        else:  # walls: grey, a little bluer and darker upwards
            c = [0.35 - 0.2 * lat, 0.37 - 0.18 * lat, 0.42 - 0.15 * lat]
        # Soft boxes: (longitude, latitude, half width, half height, intensity, tint)
        for blon, blat, bw, bh, k, t in ((-0.9, 0.45, 0.35, 0.22, 6.0, (1, 0.97, 0.92)),
                                         (1.2, 0.35, 0.25, 0.3, 4.0, (0.92, 0.96, 1)),
                                         (2.9, 0.6, 0.5, 0.12, 3.0, (1, 1, 1)),
                                         (0.0, 1.35, 1.5, 0.12, 2.5, (1, 1, 1))):
            dl = (lon - blon + math.pi) % (2 * math.pi) - math.pi
            ex = max(0.0, abs(dl) - bw) / 0.05
            ey = max(0.0, abs(lat - blat) - bh) / 0.05
            f = math.exp(-(ex * ex + ey * ey))
            c = [c[i] + k * t[i] * f for i in range(3)]
        return c
    cache = {}

    def ch(i):
        def f(x, y):
            if (x, y) not in cache:
                cache[(x, y)] = rgb(x, y)
            return cache[(x, y)][i]
        return f
    return {"R": ch(0), "G": ch(1), "B": ch(2)}


def gradient(w, h):
    return {"R": lambda x, y: 0.2 + 0.8 * (x + 0.5) / w,
            "G": lambda x, y: 0.2 + 0.8 * (y + 0.5) / h,
            "B": lambda x, y: 0.6 + 0.4 * math.sin(2 * math.pi * (x + 0.5) / w)}


def tiles(w, h):
    def grout(x, y):
        u, v = (x + 0.5) / w * 4 % 1, (y + 0.5) / h * 4 % 1
        return min(u, 1 - u, v, 1 - v) < 0.05
    def tint(x, y):  # each tile a little different
        i, j = int((x + 0.5) / w * 4), int((y + 0.5) / h * 4)
        return 0.85 + 0.15 * ((i * 7 + j * 13) % 5) / 4
    return {"R": lambda x, y: 0.8 if grout(x, y) else 0.62 * tint(x, y),
            "G": lambda x, y: 0.78 if grout(x, y) else 0.3 * tint(x, y),
            "B": lambda x, y: 0.72 if grout(x, y) else 0.18 * tint(x, y)}


def main():
    kind, out = sys.argv[1], sys.argv[2]
    w = int(sys.argv[3]) if len(sys.argv) > 3 else 64
    h = int(sys.argv[4]) if len(sys.argv) > 4 else w // 2
    if kind == "studio":
        write(out, w, h, studio(w, h))
    elif kind == "gradient":
        write(out, w, h, gradient(w, h))
    elif kind == "tiles":
        write(out, w, h, tiles(w, h))
    elif kind == "gimage":
        write(out, w, h, {"P.X": lambda x, y: x, "P.Y": lambda x, y: y, "P.Z": lambda x, y: 0})
    elif kind == "huge":
        write(out, 1, 1, {"R": lambda x, y: 1, "G": lambda x, y: 1, "B": lambda x, y: 1},
              window=(99999, 99999))
    else:
        sys.exit("make_exr.py: unknown kind " + kind)


if __name__ == "__main__":
    main()
