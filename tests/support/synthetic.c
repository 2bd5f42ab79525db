/* Synthetic meshes (synthetic.h). Every surface is wound counter-clockwise
 * seen from outside. */
#include "synthetic.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static gf_mesh *alloc_mesh(size_t nv, size_t nf) {
  gf_mesh *m = NULL;
  if (gf_mesh_create(nv, nf, 0, &m, NULL) != GF_OK) return NULL;
  return m;
}

static void set_v(gf_mesh *m, size_t i, double x, double y, double z) {
  m->positions[3 * i] = x;
  m->positions[3 * i + 1] = y;
  m->positions[3 * i + 2] = z;
}

static void set_f(gf_mesh *m, size_t i, uint32_t a, uint32_t b, uint32_t c) {
  m->faces[3 * i] = a;
  m->faces[3 * i + 1] = b;
  m->faces[3 * i + 2] = c;
}

/* Two triangles (a, b, c) and (a, c, d) of the quad a b c d. */
static void set_quad(gf_mesh *m, size_t *f, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
  set_f(m, (*f)++, a, b, c);
  set_f(m, (*f)++, a, c, d);
}

gf_mesh *gf_synth_grid(int nx, int ny) {
  gf_mesh *m = alloc_mesh((size_t)(nx + 1) * (ny + 1), (size_t)2 * nx * ny);
  if (!m) return NULL;
  for (int j = 0; j <= ny; j++)
    for (int i = 0; i <= nx; i++) set_v(m, (size_t)j * (nx + 1) + i, (double)i / nx, (double)j / ny, 0);
  size_t f = 0;
  for (int j = 0; j < ny; j++)
    for (int i = 0; i < nx; i++) {
      uint32_t a = (uint32_t)(j * (nx + 1) + i);
      set_quad(m, &f, a, a + 1, a + (uint32_t)nx + 2, a + (uint32_t)nx + 1);
    }
  return m;
}

/* ---- icosphere ---- */

typedef struct edge_cache {
  uint64_t *keys;
  uint32_t *vals;
  size_t cap;
} edge_cache;

static uint32_t midpoint(edge_cache *c, gf_mesh *m, size_t *nv, uint32_t a, uint32_t b) {
  uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
  uint64_t key = ((uint64_t)lo << 32 | hi) + 1;
  size_t h = (size_t)((key * 0x9E3779B97F4A7C15ull) >> 20) & (c->cap - 1);
  while (c->keys[h]) {
    if (c->keys[h] == key) return c->vals[h];
    h = (h + 1) & (c->cap - 1);
  }
  double *pa = m->positions + 3 * a, *pb = m->positions + 3 * b;
  double x = pa[0] + pb[0], y = pa[1] + pb[1], z = pa[2] + pb[2];
  double l = sqrt(x * x + y * y + z * z);
  uint32_t idx = (uint32_t)(*nv)++;
  set_v(m, idx, x / l, y / l, z / l);
  c->keys[h] = key;
  c->vals[h] = idx;
  return idx;
}

gf_mesh *gf_synth_sphere(int level) {
  size_t nf = 20, nv = 12;
  for (int i = 0; i < level; i++) {
    nv += nf * 3 / 2;
    nf *= 4;
  }
  gf_mesh *m = alloc_mesh(nv, nf);
  if (!m) return NULL;
  double t = (1.0 + sqrt(5.0)) / 2.0;
  double v[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                     {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  static const uint32_t f0[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                     {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                     {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                     {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int i = 0; i < 12; i++) {
    double l = sqrt(v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2]);
    set_v(m, (size_t)i, v[i][0] / l, v[i][1] / l, v[i][2] / l);
  }
  uint32_t *faces = malloc(nf * 3 * sizeof *faces);
  uint32_t *next = malloc(nf * 3 * sizeof *next);
  edge_cache c = {0};
  c.cap = 1;
  while (c.cap < nf * 4) c.cap <<= 1;
  c.keys = calloc(c.cap, sizeof *c.keys);
  c.vals = calloc(c.cap, sizeof *c.vals);
  if (!faces || !next || !c.keys || !c.vals) {
    free(faces), free(next), free(c.keys), free(c.vals);
    gf_mesh_free(m);
    return NULL;
  }
  memcpy(faces, f0, sizeof f0);
  size_t cur = 20, cnv = 12;
  for (int l = 0; l < level; l++) {
    memset(c.keys, 0, c.cap * sizeof *c.keys);
    for (size_t i = 0; i < cur; i++) {
      uint32_t a = faces[3 * i], b = faces[3 * i + 1], cc = faces[3 * i + 2];
      uint32_t ab = midpoint(&c, m, &cnv, a, b), bc = midpoint(&c, m, &cnv, b, cc),
               ca = midpoint(&c, m, &cnv, cc, a);
      uint32_t *o = next + 12 * i;
      uint32_t q[12] = {a, ab, ca, b, bc, ab, cc, ca, bc, ab, bc, ca};
      memcpy(o, q, sizeof q);
    }
    cur *= 4;
    uint32_t *tmp = faces;
    faces = next;
    next = tmp;
  }
  memcpy(m->faces, faces, nf * 3 * sizeof *faces);
  free(faces), free(next), free(c.keys), free(c.vals);
  return m;
}

gf_mesh *gf_synth_hemisphere(int rings, int segments) {
  gf_mesh *m = alloc_mesh(1 + (size_t)rings * segments, (size_t)segments * (2 * rings - 1));
  if (!m) return NULL;
  set_v(m, 0, 0, 0, 1);
  for (int i = 1; i <= rings; i++) {
    double th = 0.5 * M_PI * i / rings;
    for (int j = 0; j < segments; j++) {
      double ph = 2 * M_PI * j / segments;
      /* The equator lies exactly at z = 0. */
      double z = i == rings ? 0.0 : cos(th);
      set_v(m, 1 + (size_t)(i - 1) * segments + j, sin(th) * cos(ph), sin(th) * sin(ph), z);
    }
  }
#define HV(i, j) ((uint32_t)(1 + ((i) - 1) * segments + ((j) % segments)))
  size_t f = 0;
  for (int j = 0; j < segments; j++) set_f(m, f++, 0, HV(1, j), HV(1, j + 1));
  for (int i = 1; i < rings; i++)
    for (int j = 0; j < segments; j++) set_quad(m, &f, HV(i, j), HV(i + 1, j), HV(i + 1, j + 1), HV(i, j + 1));
#undef HV
  return m;
}

gf_mesh *gf_synth_torus(double R, double r, int nu, int nv) {
  gf_mesh *m = alloc_mesh((size_t)nu * nv, (size_t)2 * nu * nv);
  if (!m) return NULL;
  for (int i = 0; i < nu; i++)
    for (int j = 0; j < nv; j++) {
      double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      set_v(m, (size_t)i * nv + j, (R + r * cos(v)) * cos(u), (R + r * cos(v)) * sin(u), r * sin(v));
    }
  size_t f = 0;
#define TV(i, j) ((uint32_t)(((i) % nu) * nv + ((j) % nv)))
  for (int i = 0; i < nu; i++)
    for (int j = 0; j < nv; j++) set_quad(m, &f, TV(i, j), TV(i + 1, j), TV(i + 1, j + 1), TV(i, j + 1));
#undef TV
  return m;
}

gf_mesh *gf_synth_cylinder(int segments, int rows) {
  gf_mesh *m = alloc_mesh((size_t)segments * (rows + 1), (size_t)2 * segments * rows);
  if (!m) return NULL;
  for (int k = 0; k <= rows; k++)
    for (int j = 0; j < segments; j++) {
      double ph = 2 * M_PI * j / segments;
      set_v(m, (size_t)k * segments + j, cos(ph), sin(ph), -1.0 + 2.0 * k / rows);
    }
  size_t f = 0;
#define CV(j, k) ((uint32_t)((k) * segments + ((j) % segments)))
  for (int k = 0; k < rows; k++)
    for (int j = 0; j < segments; j++) set_quad(m, &f, CV(j, k), CV(j + 1, k), CV(j + 1, k + 1), CV(j, k + 1));
#undef CV
  return m;
}

/* ---- voxel surfaces ---- */

typedef struct voxels {
  int X, Y, Z, s;
  const unsigned char *occ;
  int32_t *lattice; /* (X*s+1)(Y*s+1)(Z*s+1) vertex ids, -1 unused */
} voxels;

static int filled(const voxels *v, int x, int y, int z) {
  if (x < 0 || y < 0 || z < 0 || x >= v->X || y >= v->Y || z >= v->Z) return 0;
  return v->occ[(z * v->Y + y) * v->X + x];
}

static uint32_t lattice_vertex(voxels *v, gf_mesh *m, size_t *nv, int i, int j, int k, double scale) {
  size_t idx = ((size_t)k * (v->Y * v->s + 1) + j) * (v->X * v->s + 1) + i;
  if (v->lattice[idx] < 0) {
    v->lattice[idx] = (int32_t)*nv;
    set_v(m, (*nv)++, i * scale, j * scale, k * scale);
  }
  return (uint32_t)v->lattice[idx];
}

static gf_mesh *voxel_surface(int X, int Y, int Z, const unsigned char *occ, int s) {
  voxels v = {X, Y, Z, s, occ, NULL};
  size_t faces = 0;
  static const int dir[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  /* (u, v) axes with u x v = the outward normal. */
  static const int uax[6] = {1, 2, 2, 0, 0, 1}, vax[6] = {2, 1, 0, 2, 1, 0};
  for (int z = 0; z < Z; z++)
    for (int y = 0; y < Y; y++)
      for (int x = 0; x < X; x++)
        if (filled(&v, x, y, z))
          for (int d = 0; d < 6; d++)
            if (!filled(&v, x + dir[d][0], y + dir[d][1], z + dir[d][2])) faces += (size_t)2 * s * s;
  size_t lat = (size_t)(X * s + 1) * (Y * s + 1) * (Z * s + 1);
  gf_mesh *m = alloc_mesh(lat, faces);
  v.lattice = malloc(lat * sizeof *v.lattice);
  if (!m || !v.lattice) {
    gf_mesh_free(m);
    free(v.lattice);
    return NULL;
  }
  memset(v.lattice, 0xff, lat * sizeof *v.lattice);
  size_t nv = 0, f = 0;
  double scale = 1.0 / s;
  for (int z = 0; z < Z; z++)
    for (int y = 0; y < Y; y++)
      for (int x = 0; x < X; x++) {
        if (!filled(&v, x, y, z)) continue;
        for (int d = 0; d < 6; d++) {
          if (filled(&v, x + dir[d][0], y + dir[d][1], z + dir[d][2])) continue;
          int base[3] = {x * s, y * s, z * s};
          int axis = dir[d][0] ? 0 : dir[d][1] ? 1 : 2;
          if (dir[d][axis] > 0) base[axis] += s;
          for (int b = 0; b < s; b++)
            for (int a = 0; a < s; a++) {
              uint32_t q[4];
              int corners[4][2] = {{a, b}, {a + 1, b}, {a + 1, b + 1}, {a, b + 1}};
              for (int c = 0; c < 4; c++) {
                int p[3] = {base[0], base[1], base[2]};
                p[uax[d]] += corners[c][0];
                p[vax[d]] += corners[c][1];
                q[c] = lattice_vertex(&v, m, &nv, p[0], p[1], p[2], scale);
              }
              set_quad(m, &f, q[0], q[1], q[2], q[3]);
            }
        }
      }
  free(v.lattice);
  m->vertex_count = nv; /* the arrays stay large enough */
  return m;
}

gf_mesh *gf_synth_holed_slab(int holes, int s) {
  int X = 2 * holes + 1, Y = 3, Z = 1;
  if (holes == 0) X = 1;
  unsigned char *occ = malloc((size_t)X * Y * Z);
  if (!occ) return NULL;
  for (int y = 0; y < Y; y++)
    for (int x = 0; x < X; x++) occ[y * X + x] = !(holes > 0 && y == 1 && (x & 1));
  gf_mesh *m = voxel_surface(X, Y, Z, occ, s);
  free(occ);
  return m;
}

gf_mesh *gf_synth_cube(int s) {
  unsigned char one = 1;
  gf_mesh *m = voxel_surface(1, 1, 1, &one, s);
  if (!m) return NULL;
  for (size_t i = 0; i < 3 * m->vertex_count; i++) m->positions[i] = 2 * m->positions[i] - 1;
  return m;
}

gf_mesh *gf_synth_genus4(int s, int smooth) {
  gf_mesh *m = gf_synth_holed_slab(4, s);
  if (!m || smooth <= 0) return m;
  size_t nv = m->vertex_count, nf = m->face_count;
  double *sum = malloc(3 * nv * sizeof *sum);
  unsigned *deg = malloc(nv * sizeof *deg);
  if (!sum || !deg) {
    free(sum);
    free(deg);
    gf_mesh_free(m);
    return NULL;
  }
  /* Taubin's lambda|mu smoothing: rounds the creases, keeps the size. Each
   * edge of the closed surface is in two faces, so every neighbour counts
   * twice: a uniform umbrella. */
  for (int it = 0; it < 2 * smooth; it++) {
    double step = (it & 1) ? -0.53 : 0.5;
    memset(sum, 0, 3 * nv * sizeof *sum);
    memset(deg, 0, nv * sizeof *deg);
    for (size_t f = 0; f < nf; f++)
      for (int k = 0; k < 3; k++) {
        uint32_t a = m->faces[3 * f + k], b = m->faces[3 * f + (k + 1) % 3];
        for (int c = 0; c < 3; c++) {
          sum[3 * a + c] += m->positions[3 * b + c];
          sum[3 * b + c] += m->positions[3 * a + c];
        }
        deg[a]++;
        deg[b]++;
      }
    for (size_t v = 0; v < nv; v++)
      for (int c = 0; c < 3; c++) {
        double *p = &m->positions[3 * v + c];
        *p += step * (sum[3 * v + c] / deg[v] - *p);
      }
  }
  free(sum);
  free(deg);
  return m;
}
