/* Reference geometry and fields for the pack and trace tests, written
 * independently of libgf's field build and lookup (see test_trace_util.h). */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "test_trace_util.h"

#define TU_PI 3.14159265358979323846

double tu_rand(uint64_t *s) {
  *s = *s * 6364136223846793005ull + 1442695040888963407ull;
  return (double)(*s >> 11) / 9007199254740992.0;
}

static void oct_point(double u, double v, double p[3]) {
  double s = 2 * u - 1, t = 2 * v - 1;
  double x = s, y = t, z = 1 - fabs(s) - fabs(t);
  if (z < 0) {
    x = (1 - fabs(t)) * (s < 0 ? -1 : 1);
    y = (1 - fabs(s)) * (t < 0 ? -1 : 1);
  }
  double len = sqrt(x * x + y * y + z * z);
  p[0] = x / len;
  p[1] = y / len;
  p[2] = z / len;
}

gf_gimage *tu_sphere_gimage(uint32_t N) {
  gf_gimage *g;
  if (gf_gimage_create(N, GF_MESH_NORMAL, &g, NULL) != GF_OK)
    return NULL;
  for (uint32_t y = 0; y < N; y++)
    for (uint32_t x = 0; x < N; x++) {
      double p[3];
      oct_point((double)x / (N - 1), (double)y / (N - 1), p);
      for (int k = 0; k < 3; k++) {
        g->positions[3 * (y * N + x) + k] = (float)p[k];
        g->normals[3 * (y * N + x) + k] = (float)p[k];
      }
    }
  /* The map folds the border onto itself, mirrored about each side's
   * midpoint: make mates bitwise equal, as gf-gimage does. */
  uint32_t m = N - 1;
  for (uint32_t i = 0; i <= m; i++) {
    uint32_t j = m - i;
    if (j >= i)
      continue;
    uint32_t pairs[4][4] = {{i, 0, j, 0}, {m, i, m, j}, {i, m, j, m}, {0, i, 0, j}};
    for (int q = 0; q < 4; q++) {
      size_t dst = 3 * ((size_t)pairs[q][1] * N + pairs[q][0]);
      size_t src = 3 * ((size_t)pairs[q][3] * N + pairs[q][2]);
      memcpy(g->positions + dst, g->positions + src, 12);
      memcpy(g->normals + dst, g->normals + src, 12);
    }
  }
  gf_gimage_update_bounds(g);
  return g;
}

gf_gimage *tu_torus_gimage(uint32_t N, double R, double r) {
  gf_gimage *g;
  if (gf_gimage_create(N, GF_MESH_NORMAL, &g, NULL) != GF_OK)
    return NULL;
  for (uint32_t y = 0; y < N; y++)
    for (uint32_t x = 0; x < N; x++) {
      uint32_t xs = x == N - 1 ? 0 : x, ys = y == N - 1 ? 0 : y;
      double th = 2 * TU_PI * xs / (N - 1), ph = 2 * TU_PI * ys / (N - 1);
      double p[3] = {(R + r * cos(ph)) * cos(th), (R + r * cos(ph)) * sin(th), r * sin(ph)};
      double n[3] = {cos(ph) * cos(th), cos(ph) * sin(th), sin(ph)};
      for (int k = 0; k < 3; k++) {
        g->positions[3 * (y * N + x) + k] = (float)p[k];
        g->normals[3 * (y * N + x) + k] = (float)n[k];
      }
    }
  gf_gimage_update_bounds(g);
  return g;
}

gf_field *tu_field_alloc(const gf_gimage *g, uint32_t n) {
  gf_field *f = calloc(1, sizeof *f);
  if (!f)
    return NULL;
  f->n = n;
  f->samples = 6 * n * n;
  f->row_begin = 0;
  f->row_end = f->samples;
  double ext = 0;
  for (int k = 0; k < 3; k++)
    if (g->bbox_max[k] - g->bbox_min[k] > ext)
      ext = g->bbox_max[k] - g->bbox_min[k];
  for (int k = 0; k < 3; k++) {
    f->box_min[k] = (float)(g->bbox_min[k] - 0.01 * ext);
    f->box_max[k] = (float)(g->bbox_max[k] + 0.01 * ext);
  }
  f->gimage_size = g->size;
  size_t entries = (size_t)f->samples * f->samples;
  f->uv = malloc(entries * 2 * sizeof(float));
  if (!f->uv) {
    free(f);
    return NULL;
  }
  for (size_t e = 0; e < 2 * entries; e++)
    f->uv[e] = -1.0f;
  return f;
}

void tu_field_free(gf_field *f) {
  if (!f)
    return;
  free(f->uv);
  free(f);
}

void tu_sample(const gf_field *f, uint32_t i, double p[3]) {
  uint32_t nn = f->n * f->n;
  int face = (int)(i / nn), k = face / 2;
  uint32_t r = i % nn / f->n, c = i % f->n;
  int a = k == 0 ? 1 : 0, b = k == 2 ? 1 : 2;
  p[k] = face & 1 ? f->box_max[k] : f->box_min[k];
  p[a] = f->box_min[a] + (c + 0.5) / f->n * ((double)f->box_max[a] - f->box_min[a]);
  p[b] = f->box_min[b] + (r + 0.5) / f->n * ((double)f->box_max[b] - f->box_min[b]);
}

/* Moller-Trumbore in double, two-sided. */
static int tri(const double o[3], const double d[3], const float *a, const float *b, const float *c,
               double *t, double *s1, double *s2) {
  double e1[3], e2[3], pv[3], tv[3], qv[3];
  for (int k = 0; k < 3; k++) {
    e1[k] = (double)b[k] - a[k];
    e2[k] = (double)c[k] - a[k];
    tv[k] = o[k] - a[k];
  }
  pv[0] = d[1] * e2[2] - d[2] * e2[1];
  pv[1] = d[2] * e2[0] - d[0] * e2[2];
  pv[2] = d[0] * e2[1] - d[1] * e2[0];
  double det = e1[0] * pv[0] + e1[1] * pv[1] + e1[2] * pv[2];
  if (det == 0)
    return 0;
  double inv = 1 / det;
  double u = (tv[0] * pv[0] + tv[1] * pv[1] + tv[2] * pv[2]) * inv;
  if (u < 0 || u > 1)
    return 0;
  qv[0] = tv[1] * e1[2] - tv[2] * e1[1];
  qv[1] = tv[2] * e1[0] - tv[0] * e1[2];
  qv[2] = tv[0] * e1[1] - tv[1] * e1[0];
  double v = (d[0] * qv[0] + d[1] * qv[1] + d[2] * qv[2]) * inv;
  if (v < 0 || u + v > 1)
    return 0;
  *t = (e2[0] * qv[0] + e2[1] * qv[1] + e2[2] * qv[2]) * inv;
  *s1 = u;
  *s2 = v;
  return 1;
}

int tu_mesh_hit(const gf_gimage *g, const double o[3], const double d[3], double tmin, double *t,
                double uv[2]) {
  uint32_t N = g->size;
  double best = INFINITY;
  for (uint32_t y = 0; y + 1 < N; y++)
    for (uint32_t x = 0; x + 1 < N; x++) {
      const float *p00 = g->positions + 3 * (y * N + x), *p10 = p00 + 3, *p01 = p00 + 3 * N,
                  *p11 = p01 + 3;
      double tt, s1, s2;
      if (tri(o, d, p00, p10, p11, &tt, &s1, &s2) && tt > tmin && tt < best) {
        best = tt;
        uv[0] = (x + s1 + s2) / (N - 1);
        uv[1] = (y + s2) / (N - 1);
      }
      if (tri(o, d, p00, p11, p01, &tt, &s1, &s2) && tt > tmin && tt < best) {
        best = tt;
        uv[0] = (x + s1) / (N - 1);
        uv[1] = (y + s1 + s2) / (N - 1);
      }
    }
  if (best == INFINITY)
    return 0;
  *t = best;
  return 1;
}

int tu_mesh_hit_exact(const gf_gimage *g, const double o[3], const double d[3], double tmin,
                      double *t, uint32_t *triangle) {
  /* The ray's frame: z along the largest component of d, the others
   * sheared so that the ray is the z axis through (0, 0). */
  int kz = fabs(d[1]) > fabs(d[0]) ? 1 : 0;
  if (fabs(d[2]) > fabs(d[kz]))
    kz = 2;
  int kx = (kz + 1) % 3, ky = (kx + 1) % 3;
  double sx = d[kx] / d[kz], sy = d[ky] / d[kz], sz = 1 / d[kz];
  uint32_t N = g->size;
  int found = 0;
  for (uint32_t y = 0; y + 1 < N; y++)
    for (uint32_t x = 0; x + 1 < N; x++) {
      /* p00, p10, p11, p01 */
      size_t px[4] = {(size_t)y * N + x, (size_t)y * N + x + 1, (size_t)(y + 1) * N + x + 1,
                      (size_t)(y + 1) * N + x};
      double q[4][3];
      for (int c = 0; c < 4; c++) {
        const float *p = g->positions + 3 * px[c];
        double a[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
        q[c][0] = a[kx] - sx * a[kz];
        q[c][1] = a[ky] - sy * a[kz];
        q[c][2] = sz * a[kz];
      }
      static const int corner[2][3] = {{0, 1, 2}, {0, 2, 3}};
      for (int h = 0; h < 2; h++) {
        const double *A = q[corner[h][0]], *B = q[corner[h][1]], *C = q[corner[h][2]];
        double U = C[0] * B[1] - C[1] * B[0];
        double V = A[0] * C[1] - A[1] * C[0];
        double W = B[0] * A[1] - B[1] * A[0];
        if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0))
          continue;
        double det = U + V + W;
        if (det == 0)
          continue;
        double tt = (U * A[2] + V * B[2] + W * C[2]) / det;
        /* Strictly nearer only: a tie keeps the lower index found first. */
        if (tt > tmin && (!found || tt < *t)) {
          found = 1;
          *t = tt;
          *triangle = 2 * (y * (N - 1) + x) + (uint32_t)h;
        }
      }
    }
  return found;
}

/* Fills every entry of f: the chord from sample i to sample j (the segment,
 * t in (0, 1]) through chord_uv, a miss on a face's own chords. */
static void fill_chords(gf_field *f, int (*chord_uv)(void *ctx, const double a[3],
                                                     const double d[3], double uv[2]),
                        void *ctx) {
  uint32_t S = f->samples, nn = f->n * f->n;
  for (uint32_t i = 0; i < S; i++)
    for (uint32_t j = 0; j < S; j++) {
      float *e = &f->uv[2 * ((size_t)i * S + j)];
      e[0] = e[1] = -1.0f;
      if (i / nn == j / nn)
        continue;
      double a[3], b[3], d[3], uv[2];
      tu_sample(f, i, a);
      tu_sample(f, j, b);
      for (int k = 0; k < 3; k++)
        d[k] = b[k] - a[k];
      if (chord_uv(ctx, a, d, uv)) {
        e[0] = (float)uv[0];
        e[1] = (float)uv[1];
      }
    }
}

static int mesh_chord(void *ctx, const double a[3], const double d[3], double uv[2]) {
  double t;
  return tu_mesh_hit(ctx, a, d, 0, &t, uv) && t <= 1;
}

void tu_field_brute(gf_field *f, const gf_gimage *g) {
  fill_chords(f, mesh_chord, (void *)g);
}

int tu_sphere_hit(const double o[3], const double d[3], double tmin, double *t) {
  double a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  double b = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
  double c = o[0] * o[0] + o[1] * o[1] + o[2] * o[2] - 1;
  double disc = b * b - a * c;
  if (disc < 0)
    return 0;
  double s = sqrt(disc);
  double t0 = (-b - s) / a, t1 = (-b + s) / a;
  if (t0 > tmin)
    return *t = t0, 1;
  if (t1 > tmin)
    return *t = t1, 1;
  return 0;
}

static double torus_f(double R, double r, const double p[3]) {
  double q = p[0] * p[0] + p[1] * p[1] + p[2] * p[2] + R * R - r * r;
  return q * q - 4 * R * R * (p[0] * p[0] + p[1] * p[1]);
}

int tu_torus_hit(double R, double r, const double o[3], const double d[3], double tmin, double tmax,
                 double *t) {
  double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  double step = r / 64 / len;
  double prev_t = tmin, p[3];
  for (int k = 0; k < 3; k++)
    p[k] = o[k] + prev_t * d[k];
  double prev = torus_f(R, r, p);
  for (double tt = tmin + step; tt <= tmax + step; tt += step) {
    for (int k = 0; k < 3; k++)
      p[k] = o[k] + tt * d[k];
    double cur = torus_f(R, r, p);
    if ((prev > 0) != (cur > 0)) {
      double lo = prev_t, hi = tt, flo = prev;
      for (int it = 0; it < 80; it++) {
        double mid = 0.5 * (lo + hi);
        for (int k = 0; k < 3; k++)
          p[k] = o[k] + mid * d[k];
        double fm = torus_f(R, r, p);
        if ((fm > 0) == (flo > 0))
          lo = mid, flo = fm;
        else
          hi = mid;
      }
      *t = 0.5 * (lo + hi);
      return *t > tmin && *t <= tmax;
    }
    prev = cur;
    prev_t = tt;
  }
  return 0;
}

void tu_sphere_uv(const double p[3], double uv[2]) {
  double s = fabs(p[0]) + fabs(p[1]) + fabs(p[2]);
  double x = p[0] / s, y = p[1] / s;
  if (p[2] < 0) {
    double ox = (1 - fabs(y)) * (x < 0 ? -1 : 1), oy = (1 - fabs(x)) * (y < 0 ? -1 : 1);
    x = ox;
    y = oy;
  }
  uv[0] = (x + 1) / 2;
  uv[1] = (y + 1) / 2;
}

void tu_torus_uv(double R, const double p[3], double uv[2]) {
  double th = atan2(p[1], p[0]);
  double ph = atan2(p[2], sqrt(p[0] * p[0] + p[1] * p[1]) - R);
  uv[0] = th < 0 ? th / (2 * TU_PI) + 1 : th / (2 * TU_PI);
  uv[1] = ph < 0 ? ph / (2 * TU_PI) + 1 : ph / (2 * TU_PI);
  if (uv[0] >= 1)
    uv[0] = 0;
  if (uv[1] >= 1)
    uv[1] = 0;
}

typedef struct analytic {
  int torus;
  double R, r;
} analytic;

static int analytic_chord(void *ctx, const double a[3], const double d[3], double uv[2]) {
  const analytic *an = ctx;
  double t, p[3];
  int hit = an->torus ? tu_torus_hit(an->R, an->r, a, d, 0, 1, &t)
                      : tu_sphere_hit(a, d, 0, &t) && t <= 1;
  if (!hit)
    return 0;
  for (int k = 0; k < 3; k++)
    p[k] = a[k] + t * d[k];
  if (an->torus)
    tu_torus_uv(an->R, p, uv);
  else
    tu_sphere_uv(p, uv);
  return 1;
}

static void analytic_field(gf_field *f, int torus, double R, double r) {
  analytic an = {torus, R, r};
  fill_chords(f, analytic_chord, &an);
}

void tu_field_sphere(gf_field *f) {
  analytic_field(f, 0, 0, 0);
}
void tu_field_torus(gf_field *f, double R, double r) {
  analytic_field(f, 1, R, r);
}

gf_status tu_tracer_build(const gf_gimage *g, uint32_t n, gf_field **f, gf_tracer **tr,
                          gf_error *err) {
  *f = NULL;
  *tr = NULL;
  gf_field_options fo = {0};
  fo.n = n;
  gf_status st = gf_field_build(g, &fo, f, NULL, err);
  if (st == GF_OK)
    st = gf_tracer_create(g, *f, tr, err);
  if (st != GF_OK) {
    gf_field_free(*f);
    *f = NULL;
  }
  return st;
}
