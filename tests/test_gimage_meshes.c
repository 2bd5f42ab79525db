/* Parameterized synthetic meshes (test_gimage_meshes.h). Every position a
 * seam shares is computed from integers alone, so its copies are bitwise
 * equal, and every surface is turned to face outwards. */
#include "test_gimage_meshes.h"

#include <math.h>
#include <stdlib.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* (m+1)^2 vertices with uv (i/m, j/m), faces split along the p00-p11
 * diagonal like the geometry image's own quads. */
static gf_mesh *grid_mesh(int m) {
  gf_mesh *g = NULL;
  size_t nv = (size_t)(m + 1) * (m + 1), nf = 2 * (size_t)m * m;
  if (gf_mesh_create(nv, nf, GF_MESH_UV, &g, NULL) != GF_OK)
    return NULL;
  for (int j = 0; j <= m; j++)
    for (int i = 0; i <= m; i++) {
      size_t v = (size_t)j * (m + 1) + i;
      g->uv[2 * v] = (double)i / m;
      g->uv[2 * v + 1] = (double)j / m;
    }
  size_t f = 0;
  for (int j = 0; j < m; j++)
    for (int i = 0; i < m; i++) {
      uint32_t a = (uint32_t)(j * (m + 1) + i), b = a + 1, c = a + (uint32_t)m + 2,
               d = a + (uint32_t)m + 1;
      uint32_t *t = g->faces + 3 * f;
      t[0] = a, t[1] = b, t[2] = c, t[3] = a, t[4] = c, t[5] = d;
      f += 2;
    }
  return g;
}

/* Mirrors x when the surface's signed volume is negative, so that the
 * positively oriented uv triangles face outwards. */
static void orient_outwards(gf_mesh *g) {
  double vol = 0;
  for (size_t f = 0; f < g->face_count; f++) {
    const double *a = g->positions + 3 * (size_t)g->faces[3 * f],
                 *b = g->positions + 3 * (size_t)g->faces[3 * f + 1],
                 *c = g->positions + 3 * (size_t)g->faces[3 * f + 2];
    vol += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  if (vol < 0)
    for (size_t v = 0; v < g->vertex_count; v++)
      g->positions[3 * v] = -g->positions[3 * v];
}

/* The border slide of shift 1: the square mapped onto itself radially so
 * that its border moves by half a side (sigma' = sigma - 1/2). Grid point
 * (i, j) over m (m even) lands on (*a, *b); on the border the result is exact,
 * as integers over m in (*ia, *ib), and the return value is 1. */
static int slide(long i, long j, long m, long *ia, long *ib, double *a, double *b);
static void flip_quad(gf_mesh *g, int m, int i, int j);

static void torus_point(double a, double b, double *p) {
  double th = 2 * M_PI * a, ph = 2 * M_PI * b;
  p[0] = (1 + 0.35 * cos(ph)) * cos(th);
  p[1] = (1 + 0.35 * cos(ph)) * sin(th);
  p[2] = 0.35 * sin(ph);
}

gf_mesh *gimage_synth_torus(int m, int shift) {
  gf_mesh *g = grid_mesh(m);
  if (!g)
    return NULL;
  for (long j = 0; j <= m; j++)
    for (long i = 0; i <= m; i++) {
      double *p = g->positions + 3 * ((size_t)j * (m + 1) + (size_t)i);
      long ia = i, ib = j;
      double a, b;
      if (!shift || slide(i, j, m, &ia, &ib, &a, &b))
        torus_point((double)(ia % m) / m, (double)(ib % m) / m, p);
      else
        torus_point(a, b, p);
    }
  /* The slide straightens the corners (1,0) and (0,1): the grid triangle
   * there with three corners on the border would lie flat along the cut,
   * on both of its sides at once. The other diagonal avoids it. */
  if (shift) {
    flip_quad(g, m, m - 1, 0);
    flip_quad(g, m, 0, m - 1);
  }
  orient_outwards(g);
  return g;
}

/* The border point at perimeter position k / m (sigma = k / m), as integer
 * coordinates over m. */
static void border_point(long k, long m, long *a, long *b) {
  k = ((k % (4 * m)) + 4 * m) % (4 * m);
  if (k < m)
    *a = k, *b = 0;
  else if (k < 2 * m)
    *a = m, *b = k - m;
  else if (k < 3 * m)
    *a = 3 * m - k, *b = m;
  else
    *a = 0, *b = 4 * m - k;
}

static int slide(long i, long j, long m, long *ia, long *ib, double *a, double *b) {
  long qx = 2 * i - m, qy = 2 * j - m; /* 2m (uv - centre) */
  long t = labs(qx) > labs(qy) ? labs(qx) : labs(qy);
  if (t == m) {
    long k;
    if (j == 0)
      k = i;
    else if (i == m)
      k = m + j;
    else if (j == m)
      k = 3 * m - i;
    else
      k = 4 * m - j;
    border_point(k - m / 2, m, ia, ib);
    return 1;
  }
  if (t == 0) {
    *a = *b = 0.5;
    return 0;
  }
  /* the border point along the ray from the centre, moved along the border
   * by half a side, pulled back by the same square radius */
  double bx = 0.5 + 0.5 * qx / (double)t, by = 0.5 + 0.5 * qy / (double)t;
  double sigma;
  if (by <= 0)
    sigma = bx;
  else if (bx >= 1)
    sigma = 1 + by;
  else if (by >= 1)
    sigma = 3 - bx;
  else
    sigma = 4 - by;
  sigma -= 0.5;
  if (sigma < 0)
    sigma += 4;
  double ex, ey;
  if (sigma < 1)
    ex = sigma, ey = 0;
  else if (sigma < 2)
    ex = 1, ey = sigma - 1;
  else if (sigma < 3)
    ex = 3 - sigma, ey = 1;
  else
    ex = 0, ey = 4 - sigma;
  double r = (double)t / m;
  *a = 0.5 + r * (ex - 0.5);
  *b = 0.5 + r * (ey - 0.5);
  return 0;
}

/* Splits the quad at grid cell (i, j) along its other diagonal. */
static void flip_quad(gf_mesh *g, int m, int i, int j) {
  uint32_t a = (uint32_t)(j * (m + 1) + i), b = a + 1, c = a + (uint32_t)m + 2,
           d = a + (uint32_t)m + 1;
  uint32_t *t = g->faces + 6 * ((size_t)j * m + (size_t)i);
  t[0] = a, t[1] = b, t[2] = d, t[3] = b, t[4] = c, t[5] = d;
}

gf_mesh *gimage_synth_sphere(int m) {
  gf_mesh *g = grid_mesh(m);
  if (!g)
    return NULL;
  /* The octahedral map: on [-1,1]^2 the diamond |x|+|y| <= 1 is the upper
   * hemisphere, the four corner triangles fold over to the lower one.
   * Coordinates are (2i - m) / m, exact, and only |x|, |y| enter on the
   * border, so mirrored border points are bitwise equal. */
  for (int j = 0; j <= m; j++)
    for (int i = 0; i <= m; i++) {
      double x = (double)(2 * i - m) / m, y = (double)(2 * j - m) / m;
      double ax = fabs(x), ay = fabs(y), z = 1 - ax - ay, px = x, py = y;
      if (z < 0) {
        /* + 0.0 turns -0 into +0: the copies must be bitwise equal */
        px = (1 - ay) * (x < 0 ? -1 : 1) + 0.0;
        py = (1 - ax) * (y < 0 ? -1 : 1) + 0.0;
      }
      double l = sqrt(px * px + py * py + z * z);
      double *p = g->positions + 3 * ((size_t)j * (m + 1) + i);
      p[0] = px / l, p[1] = py / l, p[2] = z / l;
    }
  orient_outwards(g);
  return g;
}

gf_mesh *gimage_synth_disk(int m) {
  gf_mesh *g = grid_mesh(m);
  if (!g)
    return NULL;
  for (int j = 0; j <= m; j++)
    for (int i = 0; i <= m; i++) {
      double u = (double)i / m, v = (double)j / m;
      double *p = g->positions + 3 * ((size_t)j * (m + 1) + i);
      p[0] = u, p[1] = v, p[2] = 0.15 * sin(M_PI * u) * sin(2 * M_PI * v);
    }
  return g;
}
