/* Closest-point queries on a triangle set: a bounding volume hierarchy split
 * at the median centroid along the longest axis, traversed nearest child
 * first and pruned by the box distance. Used by the error measurement
 * (gimage_error.c) and the texture lookup (gimage_texture.c); gf-field has
 * its own ray BVH.
 *
 * The point-triangle distance follows the Voronoi-region case analysis of
 * Ericson, Real-Time Collision Detection (2005), section 5.1.5. */
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gimage_internal.h"

#define LEAF_SIZE 4

double gimage_closest_on_triangle(const double p[3], const double a[3], const double b[3],
                                  const double c[3], double out[3], double bary[3]) {
  double ab[3], ac[3], ap[3], bp[3], cp[3];
  for (int k = 0; k < 3; k++) {
    ab[k] = b[k] - a[k];
    ac[k] = c[k] - a[k];
    ap[k] = p[k] - a[k];
    bp[k] = p[k] - b[k];
    cp[k] = p[k] - c[k];
  }
#define DOT(u, v) ((u)[0] * (v)[0] + (u)[1] * (v)[1] + (u)[2] * (v)[2])
  double d1 = DOT(ab, ap), d2 = DOT(ac, ap), d3 = DOT(ab, bp), d4 = DOT(ac, bp);
  double d5 = DOT(ab, cp), d6 = DOT(ac, cp);
  double vc = d1 * d4 - d3 * d2, vb = d5 * d2 - d1 * d6, va = d3 * d6 - d5 * d4;
  double wa, wb, wc;
  /* The regions in Ericson's order: vertex a, vertex b, edge ab, vertex c,
   * edge ac, edge bc, the face. */
  if (d1 <= 0 && d2 <= 0) {
    wa = 1, wb = 0, wc = 0;
  } else if (d3 >= 0 && d4 <= d3) {
    wa = 0, wb = 1, wc = 0;
  } else if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    double v = d1 / (d1 - d3);
    wa = 1 - v, wb = v, wc = 0;
  } else if (d6 >= 0 && d5 <= d6) {
    wa = 0, wb = 0, wc = 1;
  } else if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    double w = d2 / (d2 - d6);
    wa = 1 - w, wb = 0, wc = w;
  } else if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    wa = 0, wb = 1 - w, wc = w;
  } else if (!(va + vb + vc > 0)) { /* degenerate triangle: fall back to its vertices */
    double da = DOT(ap, ap), db = DOT(bp, bp), dc = DOT(cp, cp);
    wa = da <= db && da <= dc, wb = !wa && db <= dc, wc = !wa && !wb;
  } else {
    double denom = va + vb + vc;
    double v = vb / denom, w = vc / denom;
    wa = 1 - v - w, wb = v, wc = w;
  }
#undef DOT
  bary[0] = wa, bary[1] = wb, bary[2] = wc;
  double d = 0;
  for (int k = 0; k < 3; k++) {
    out[k] = wa * a[k] + wb * b[k] + wc * c[k];
    double e = p[k] - out[k];
    d += e * e;
  }
  return d;
}

typedef struct build_ctx {
  gimage_bvh *bvh;
  double *centroid; /* 3 per triangle */
  size_t cap;
} build_ctx;

static float round_down(double v) {
  float f = (float)v;
  return (double)f > v ? nextafterf(f, -INFINITY) : f;
}

static float round_up(double v) {
  float f = (float)v;
  return (double)f < v ? nextafterf(f, INFINITY) : f;
}

static int less(const build_ctx *c, int axis, uint32_t x, uint32_t y) {
  double a = c->centroid[3 * x + axis], b = c->centroid[3 * y + axis];
  return a < b || (a == b && x < y);
}

/* Quickselect: rearranges order[lo, hi) so that order[mid] holds the
 * element of that rank, smaller ones before it and larger ones after. Keys
 * are distinct (ties go to the triangle index), so a two-way partition around
 * a median-of-three pivot always makes progress. */
static void select_median(const build_ctx *c, uint32_t *o, size_t lo, size_t hi, size_t mid,
                          int axis) {
  while (hi - lo > 1) {
    size_t a = lo, b = lo + (hi - lo) / 2, d = hi - 1, m;
    if (less(c, axis, o[a], o[b]))
      m = less(c, axis, o[b], o[d]) ? b : (less(c, axis, o[a], o[d]) ? d : a);
    else
      m = less(c, axis, o[a], o[d]) ? a : (less(c, axis, o[b], o[d]) ? d : b);
    uint32_t pivot = o[m];
    o[m] = o[hi - 1];
    o[hi - 1] = pivot;
    size_t store = lo;
    for (size_t i = lo; i + 1 < hi; i++)
      if (less(c, axis, o[i], pivot)) {
        uint32_t t = o[i];
        o[i] = o[store];
        o[store++] = t;
      }
    o[hi - 1] = o[store];
    o[store] = pivot;
    if (store == mid)
      return;
    if (mid < store)
      hi = store;
    else
      lo = store + 1;
  }
}

static void build_node(build_ctx *c, size_t lo, size_t hi) {
  gimage_bvh *b = c->bvh;
  size_t self = b->node_count++;
  gimage_bvh_node *nd = &b->nodes[self];
  double blo[3] = {INFINITY, INFINITY, INFINITY}, bhi[3] = {-INFINITY, -INFINITY, -INFINITY};
  double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = lo; i < hi; i++) {
    uint32_t t = b->order[i];
    for (int v = 0; v < 3; v++) {
      const double *p = b->positions + 3 * (size_t)b->faces[3 * (size_t)t + v];
      for (int k = 0; k < 3; k++) {
        if (p[k] < blo[k])
          blo[k] = p[k];
        if (p[k] > bhi[k])
          bhi[k] = p[k];
      }
    }
    for (int k = 0; k < 3; k++) {
      double q = c->centroid[3 * (size_t)t + k];
      if (q < clo[k])
        clo[k] = q;
      if (q > chi[k])
        chi[k] = q;
    }
  }
  for (int k = 0; k < 3; k++) {
    nd->lo[k] = round_down(blo[k]);
    nd->hi[k] = round_up(bhi[k]);
  }
  if (hi - lo <= LEAF_SIZE) {
    nd->index = (uint32_t)lo;
    nd->count = (uint32_t)(hi - lo);
    return;
  }
  int axis = 0;
  for (int k = 1; k < 3; k++)
    if (chi[k] - clo[k] > chi[axis] - clo[axis])
      axis = k;
  size_t mid = lo + (hi - lo) / 2;
  select_median(c, b->order, lo, hi, mid, axis);
  nd->count = 0;
  build_node(c, lo, mid);
  b->nodes[self].index = (uint32_t)b->node_count;
  build_node(c, mid, hi);
}

gf_status gimage_bvh_build(gimage_bvh *b, const double *positions, const uint32_t *faces,
                           size_t tri_count) {
  memset(b, 0, sizeof *b);
  b->positions = positions;
  b->faces = faces;
  b->tri_count = tri_count;
  if (tri_count == 0)
    return GF_OK;
  /* A median split of n > LEAF_SIZE items never makes more than 2n nodes. */
  b->nodes = malloc(2 * tri_count * sizeof *b->nodes + sizeof *b->nodes);
  b->order = malloc(tri_count * sizeof *b->order);
  build_ctx c = {b, malloc(3 * tri_count * sizeof(double)), 0};
  if (!b->nodes || !b->order || !c.centroid) {
    free(c.centroid);
    gimage_bvh_free(b);
    return GF_ERR_NOMEM;
  }
  for (size_t t = 0; t < tri_count; t++) {
    b->order[t] = (uint32_t)t;
    for (int k = 0; k < 3; k++) {
      double s = 0;
      for (int v = 0; v < 3; v++)
        s += positions[3 * (size_t)faces[3 * t + v] + k];
      c.centroid[3 * t + k] = s / 3;
    }
  }
  build_node(&c, 0, tri_count);
  free(c.centroid);
  return GF_OK;
}

void gimage_bvh_free(gimage_bvh *b) {
  if (!b)
    return;
  free(b->nodes);
  free(b->order);
  memset(b, 0, sizeof *b);
}

static double box_d2(const gimage_bvh_node *n, const double p[3]) {
  double d = 0;
  for (int k = 0; k < 3; k++) {
    double e = 0;
    if (p[k] < n->lo[k])
      e = n->lo[k] - p[k];
    else if (p[k] > n->hi[k])
      e = p[k] - n->hi[k];
    d += e * e;
  }
  return d;
}

/* Takes triangle t as the answer when it is strictly nearer than the best so far. */
static void try_triangle(const gimage_bvh *b, const double p[3], uint32_t t, gimage_hit *hit) {
  const uint32_t *f = b->faces + 3 * (size_t)t;
  double q[3], w[3];
  double d = gimage_closest_on_triangle(p, b->positions + 3 * (size_t)f[0],
                                        b->positions + 3 * (size_t)f[1],
                                        b->positions + 3 * (size_t)f[2], q, w);
  if (d < hit->d2) {
    hit->d2 = d;
    hit->tri = t;
    memcpy(hit->point, q, sizeof q);
    memcpy(hit->bary, w, sizeof w);
  }
}

void gimage_bvh_closest(const gimage_bvh *b, const double p[3], double max_d2, gimage_hit *hit) {
  uint32_t seed = hit->tri;
  hit->d2 = max_d2;
  hit->tri = UINT32_MAX;
  if (!b->tri_count)
    return;
  /* Neighbouring queries land on neighbouring triangles: the last answer
   * bounds this one, and prunes most of the tree at once. */
  if (seed < b->tri_count)
    try_triangle(b, p, seed, hit);
  uint32_t stack[128];
  double stack_d[128];
  int sp = 0;
  double d0 = box_d2(&b->nodes[0], p);
  if (!(d0 < hit->d2))
    return;
  stack[sp] = 0;
  stack_d[sp++] = d0;
  while (sp > 0) {
    sp--;
    if (!(stack_d[sp] < hit->d2))
      continue;
    const gimage_bvh_node *n = &b->nodes[stack[sp]];
    if (n->count) {
      for (uint32_t i = 0; i < n->count; i++)
        try_triangle(b, p, b->order[n->index + i], hit);
      continue;
    }
    uint32_t l = stack[sp] + 1, r = n->index;
    double dl = box_d2(&b->nodes[l], p), dr = box_d2(&b->nodes[r], p);
    /* Push the farther child first so that the nearer is visited first. */
    if (dl <= dr) {
      if (dr < hit->d2 && sp < 128)
        stack[sp] = r, stack_d[sp++] = dr;
      if (dl < hit->d2 && sp < 128)
        stack[sp] = l, stack_d[sp++] = dl;
    } else {
      if (dl < hit->d2 && sp < 128)
        stack[sp] = l, stack_d[sp++] = dl;
      if (dr < hit->d2 && sp < 128)
        stack[sp] = r, stack_d[sp++] = dr;
    }
  }
}

/* ---- The same tree over a geometry image's own mesh -------------------------
 * The image's triangles come on a grid, so the hierarchy can follow it:
 * halve the rectangle of quads along its longer side down to one or two
 * quads. No sorting, a tree of boxes that are tight where the surface is
 * smooth, and a build in linear time. */

typedef struct grid_ctx {
  gimage_bvh *bvh;
  size_t n; /* pixels per side */
  size_t filled;
} grid_ctx;

static void grid_node(grid_ctx *g, size_t x0, size_t y0, size_t x1, size_t y1) {
  gimage_bvh *b = g->bvh;
  size_t self = b->node_count++;
  size_t w = x1 - x0, h = y1 - y0;
  if (w * h <= 2) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t y = y0; y <= y1; y++)
      for (size_t x = x0; x <= x1; x++) {
        const double *p = b->positions + 3 * (y * g->n + x);
        for (int k = 0; k < 3; k++) {
          if (p[k] < lo[k])
            lo[k] = p[k];
          if (p[k] > hi[k])
            hi[k] = p[k];
        }
      }
    gimage_bvh_node *nd = &b->nodes[self];
    for (int k = 0; k < 3; k++)
      nd->lo[k] = round_down(lo[k]), nd->hi[k] = round_up(hi[k]);
    nd->index = (uint32_t)g->filled;
    nd->count = (uint32_t)(2 * w * h);
    for (size_t y = y0; y < y1; y++)
      for (size_t x = x0; x < x1; x++) {
        uint32_t t = (uint32_t)(2 * (y * (g->n - 1) + x));
        b->order[g->filled++] = t;
        b->order[g->filled++] = t + 1;
      }
    return;
  }
  size_t right;
  if (w >= h) {
    size_t xm = x0 + w / 2;
    grid_node(g, x0, y0, xm, y1);
    right = b->node_count;
    grid_node(g, xm, y0, x1, y1);
  } else {
    size_t ym = y0 + h / 2;
    grid_node(g, x0, y0, x1, ym);
    right = b->node_count;
    grid_node(g, x0, ym, x1, y1);
  }
  gimage_bvh_node *nd = &b->nodes[self];
  const gimage_bvh_node *l = &b->nodes[self + 1], *r = &b->nodes[right];
  for (int k = 0; k < 3; k++) {
    nd->lo[k] = l->lo[k] < r->lo[k] ? l->lo[k] : r->lo[k];
    nd->hi[k] = l->hi[k] > r->hi[k] ? l->hi[k] : r->hi[k];
  }
  nd->index = (uint32_t)right;
  nd->count = 0;
}

gf_status gimage_bvh_build_grid(gimage_bvh *b, const double *positions, const uint32_t *faces,
                                size_t n) {
  memset(b, 0, sizeof *b);
  b->positions = positions;
  b->faces = faces;
  if (n < 2)
    return GF_OK;
  size_t quads = (n - 1) * (n - 1);
  b->tri_count = 2 * quads;
  b->nodes = malloc((2 * quads + 1) * sizeof *b->nodes);
  b->order = malloc(2 * quads * sizeof *b->order);
  if (!b->nodes || !b->order) {
    gimage_bvh_free(b);
    return GF_ERR_NOMEM;
  }
  grid_ctx g = {b, n, 0};
  grid_node(&g, 0, 0, n - 1, n - 1);
  assert(g.filled == b->tri_count && b->node_count <= 2 * quads + 1);
  return GF_OK;
}
