#!/usr/bin/env python3
"""Writes the analytic mirror shapes of the example scenes as OBJ meshes with
exact vertex normals: ball.obj (unit sphere), torus.obj (R = 1, r = 0.4 about
z) and bowl.obj (a spherical cap of the unit sphere, concave side up +z, its
normals pointing into the bowl) and floor.obj (a square of the plane y = 0). Deterministic: run once, the files are
checked in (python3 make-meshes.py, in this folder)."""
import math


def icosphere(level):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    v = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in v]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(level):
        mid = {}

        def m(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                p = [(v[a][k] + v[b][k]) / 2 for k in range(3)]
                l = math.sqrt(sum(c * c for c in p))
                v.append(tuple(c / l for c in p))
                mid[key] = len(v) - 1
            return mid[key]
        nf = []
        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            nf += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = nf
    return v, list(v), f


def torus(R, r, nu, nv):
    v, n, f = [], [], []
    for i in range(nu):
        u = 2 * math.pi * i / nu
        for j in range(nv):
            w = 2 * math.pi * j / nv
            v.append(((R + r * math.cos(w)) * math.cos(u), (R + r * math.cos(w)) * math.sin(u),
                      r * math.sin(w)))
            n.append((math.cos(w) * math.cos(u), math.cos(w) * math.sin(u), math.sin(w)))
    for i in range(nu):
        for j in range(nv):
            a = i * nv + j
            b = ((i + 1) % nu) * nv + j
            c = ((i + 1) % nu) * nv + (j + 1) % nv
            d = i * nv + (j + 1) % nv
            f += [(a, b, c), (a, c, d)]
    return v, n, f


def bowl(theta_max, rings, segments):
    v, n, f = [(0.0, 0.0, -1.0)], [(0.0, 0.0, 1.0)], []
    for i in range(1, rings + 1):
        th = theta_max * i / rings
        for j in range(segments):
            ph = 2 * math.pi * j / segments
            p = (math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), -math.cos(th))
            v.append(p)
            n.append(tuple(-c for c in p))  # into the bowl
    for j in range(segments):
        f.append((0, 1 + (j + 1) % segments, 1 + j))
    for i in range(1, rings):
        for j in range(segments):
            a = 1 + (i - 1) * segments + j
            b = 1 + (i - 1) * segments + (j + 1) % segments
            c = 1 + i * segments + (j + 1) % segments
            d = 1 + i * segments + j
            f += [(a, c, b), (a, d, c)]
    return v, n, f


def floor(k):
    v, n, f = [], [], []
    for i in range(k + 1):
        for j in range(k + 1):
            v.append((-1 + 2.0 * j / k, 0.0, -1 + 2.0 * i / k))
            n.append((0.0, 1.0, 0.0))
    for i in range(k):
        for j in range(k):
            a = i * (k + 1) + j
            f += [(a, a + k + 1, a + k + 2), (a, a + k + 2, a + 1)]
    return v, n, f


def orient(v, n, f):
    """Makes every face counter-clockwise seen from its vertices' normal side."""
    out = []
    for a, b, c in f:
        e1 = [v[b][k] - v[a][k] for k in range(3)]
        e2 = [v[c][k] - v[a][k] for k in range(3)]
        fn = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
              e1[0] * e2[1] - e1[1] * e2[0])
        s = sum(fn[k] * (n[a][k] + n[b][k] + n[c][k]) for k in range(3))
        out.append((a, b, c) if s > 0 else (a, c, b))
    return out


def write(path, comment, v, n, f):
    with open(path, "w") as out:
        out.write("# %s\n# written by make-meshes.py\n" % comment)
        for p in v:
            out.write("v %.9g %.9g %.9g\n" % p)
        for p in n:
            out.write("vn %.9g %.9g %.9g\n" % p)
        for a, b, c in orient(v, n, f):
            out.write("f %d//%d %d//%d %d//%d\n" % (a + 1, a + 1, b + 1, b + 1, c + 1, c + 1))


write("ball.obj", "unit sphere, icosahedron subdivided 4 times", *icosphere(4))
write("torus.obj", "torus about z, R = 1, r = 0.4, 96 x 36 quads", *torus(1.0, 0.4, 96, 36))
write("floor.obj", "the square [-1,1]^2 of the plane y = 0, facing +y, 16 x 16 quads", *floor(16))
write("bowl.obj", "spherical cap of the unit sphere, 70 degrees, concave side up",
      *bowl(math.radians(70), 28, 72))
