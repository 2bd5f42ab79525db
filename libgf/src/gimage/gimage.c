/* The gf_gimage container (gf/gimage.h): allocation, bounds, the source
 * hash, the image's own mesh and its welded topology; and the small helpers
 * the other gimage_*.c files share (welding). */
/* madvise() and MADV_HUGEPAGE are not POSIX. */
#define _DEFAULT_SOURCE
#include <assert.h>
#include <float.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>

#include "common/util.h"
#include "gf/gimage.h"
#include "gimage_internal.h"

/* A zeroed array of n floats. Arrays from 256 KiB up are aligned to 2 MiB
 * and offered to the kernel as huge pages: first touching a fresh image 4
 * KiB at a time costs more (in page faults) than computing it; at 513^2 this
 * halves the time of gf_gimage_build(). */
static float *pixel_array(size_t n) {
  size_t bytes = n * sizeof(float);
  const size_t huge = (size_t)2 << 20;
  if (bytes < huge / 8)
    return calloc(n, sizeof(float));
  void *p = NULL;
  size_t rounded = (bytes + huge - 1) / huge * huge;
  if (posix_memalign(&p, huge, rounded))
    return NULL;
#ifdef MADV_HUGEPAGE
  madvise(p, rounded, MADV_HUGEPAGE);
#endif
  memset(p, 0, bytes);
  return p;
}

gf_status gf_gimage_create(uint32_t size, unsigned attributes, gf_gimage **out, gf_error *err) {
  *out = NULL;
  if (size < GF_GIMAGE_MIN_SIZE || size > GF_GIMAGE_MAX_SIZE)
    return gf_error_set(err, GF_ERR_LIMIT, "geometry image size %u is out of range [%d, %d]", size,
                        GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE);
  gf_gimage *g = calloc(1, sizeof *g);
  if (!g)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  size_t n = (size_t)size * size * 3;
  g->size = size;
  g->positions = pixel_array(n);
  if (attributes & GF_MESH_NORMAL)
    g->normals = pixel_array(n);
  if (attributes & GF_MESH_COLOR)
    g->colors = pixel_array(n);
  if (!g->positions || ((attributes & GF_MESH_NORMAL) && !g->normals) ||
      ((attributes & GF_MESH_COLOR) && !g->colors)) {
    gf_gimage_free(g);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %ux%u geometry image", size, size);
  }
  *out = g;
  return GF_OK;
}

void gf_gimage_free(gf_gimage *g) {
  if (!g)
    return;
  free(g->positions);
  free(g->normals);
  free(g->colors);
  free(g);
}

void gf_gimage_update_bounds(gf_gimage *g) {
  size_t n = (size_t)g->size * g->size;
  for (int k = 0; k < 3; k++) {
    g->bbox_min[k] = DBL_MAX;
    g->bbox_max[k] = -DBL_MAX;
  }
  for (size_t i = 0; i < n; i++)
    for (int k = 0; k < 3; k++) {
      double v = g->positions[3 * i + k];
      if (v < g->bbox_min[k])
        g->bbox_min[k] = v;
      if (v > g->bbox_max[k])
        g->bbox_max[k] = v;
    }
}

uint64_t gf_gimage_source_hash(const gf_mesh *m) {
  uint64_t h = GF_FNV64_BASIS;
  if (!m)
    return h;
  for (size_t i = 0; i < 3 * m->vertex_count; i++) {
    uint64_t bits;
    memcpy(&bits, &m->positions[i], 8);
    h = gf_fnv64(h, bits, 8);
  }
  for (size_t i = 0; i < 3 * m->face_count; i++)
    h = gf_fnv64(h, m->faces[i], 4);
  return h;
}

/* ---- Welding -------------------------------------------------------------- */

/* FNV-1a of the bytes, its high bits folded down: the table is indexed by
 * the low ones. */
static uint64_t hash_bytes(const unsigned char *p, size_t n) {
  uint64_t h = GF_FNV64_BASIS;
  for (size_t i = 0; i < n; i++)
    h = gf_fnv64(h, p[i], 1);
  return h ^ (h >> 29);
}

gf_status gimage_weld(const void *data, size_t count, size_t stride, size_t elem, uint32_t *ids) {
  size_t cap = 16;
  while (cap < 2 * count)
    cap <<= 1;
  uint32_t *table = malloc(cap * sizeof *table);
  if (!table)
    return GF_ERR_NOMEM;
  memset(table, 0xff, cap * sizeof *table);
  const unsigned char *base = data;
  for (size_t i = 0; i < count; i++) {
    const unsigned char *p = base + i * stride;
    size_t h = (size_t)hash_bytes(p, elem) & (cap - 1);
    for (;;) {
      uint32_t j = table[h];
      if (j == UINT32_MAX) {
        table[h] = (uint32_t)i;
        ids[i] = (uint32_t)i;
        break;
      }
      if (memcmp(base + (size_t)j * stride, p, elem) == 0) {
        ids[i] = j;
        break;
      }
      h = (h + 1) & (cap - 1);
    }
  }
  free(table);
  return GF_OK;
}

/* ---- The image as a mesh ---------------------------------------------------- */

gf_status gf_gimage_to_mesh(const gf_gimage *g, gf_mesh **out, gf_error *err) {
  *out = NULL;
  if (!g || g->size < GF_GIMAGE_MIN_SIZE)
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_gimage_to_mesh: no image");
  size_t n = g->size, nv = n * n, nf = 2 * (n - 1) * (n - 1);
  unsigned attr = GF_MESH_UV | (g->normals ? GF_MESH_NORMAL : 0) | (g->colors ? GF_MESH_COLOR : 0);
  gf_mesh *m = NULL;
  gf_status s = gf_mesh_create(nv, nf, attr, &m, err);
  if (s)
    return s;
  double inv = 1.0 / (double)(n - 1);
  for (size_t y = 0; y < n; y++)
    for (size_t x = 0; x < n; x++) {
      size_t i = y * n + x;
      for (int k = 0; k < 3; k++)
        m->positions[3 * i + k] = g->origin[k] + g->positions[3 * i + k];
      m->uv[2 * i] = (double)x * inv;
      m->uv[2 * i + 1] = (double)y * inv;
    }
  if (g->normals)
    memcpy(m->normals, g->normals, 3 * nv * sizeof(float));
  if (g->colors)
    memcpy(m->colors, g->colors, 3 * nv * sizeof(float));
  size_t f = 0;
  for (size_t y = 0; y + 1 < n; y++)
    for (size_t x = 0; x + 1 < n; x++) {
      uint32_t p00 = (uint32_t)(y * n + x), p10 = p00 + 1, p01 = p00 + (uint32_t)n, p11 = p01 + 1;
      uint32_t *t = m->faces + 3 * f;
      t[0] = p00, t[1] = p10, t[2] = p11;
      t[3] = p00, t[4] = p11, t[5] = p01;
      f += 2;
    }
  *out = m;
  return GF_OK;
}

static int cmp_u64(const void *a, const void *b) {
  uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
  return x < y ? -1 : x > y;
}

gf_status gf_gimage_topology_of(const gf_gimage *g, gf_gimage_topology *t, gf_error *err) {
  memset(t, 0, sizeof *t);
  if (!g || g->size < GF_GIMAGE_MIN_SIZE)
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_gimage_topology_of: no image");
  size_t n = g->size, nv = n * n;
  uint32_t *ids = malloc(nv * sizeof *ids);
  /* Each kept triangle adds its three directed edges, keyed (lo, hi) with
   * the direction in the lowest bit. */
  size_t cap = 6 * (n - 1) * (n - 1);
  uint64_t *keys = malloc(cap * sizeof *keys);
  if (!ids || !keys || gimage_weld(g->positions, nv, 3 * sizeof(float), 3 * sizeof(float), ids)) {
    free(ids);
    free(keys);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory welding a %zux%zu geometry image", n, n);
  }
  for (size_t i = 0; i < nv; i++)
    t->welded_vertices += ids[i] == i;
  size_t ne = 0;
  for (size_t y = 0; y + 1 < n; y++)
    for (size_t x = 0; x + 1 < n; x++) {
      size_t p00 = y * n + x;
      uint32_t q[2][3] = {{ids[p00], ids[p00 + 1], ids[p00 + n + 1]},
                          {ids[p00], ids[p00 + n + 1], ids[p00 + n]}};
      for (int k = 0; k < 2; k++) {
        uint32_t *v = q[k];
        if (v[0] == v[1] || v[1] == v[2] || v[2] == v[0]) {
          t->degenerate_triangles++;
          continue;
        }
        for (int e = 0; e < 3; e++) {
          uint32_t a = v[e], b = v[(e + 1) % 3];
          uint64_t lo = a < b ? a : b, hi = a < b ? b : a;
          keys[ne++] = (lo << 33) | (hi << 1) | (uint64_t)(a > b);
        }
      }
    }
  qsort(keys, ne, sizeof *keys, cmp_u64);
  for (size_t i = 0; i < ne;) {
    size_t j = i, fwd = 0;
    while (j < ne && (keys[j] >> 1) == (keys[i] >> 1))
      fwd += !(keys[j++] & 1);
    size_t c = j - i;
    t->edges++;
    if (c == 1)
      t->boundary_edges++;
    else if (c > 2)
      t->nonmanifold_edges++;
    else if (fwd != 1)
      t->inconsistent_edges++;
    i = j;
  }
  free(ids);
  free(keys);
  return GF_OK;
}
