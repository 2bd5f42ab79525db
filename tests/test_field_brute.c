/* gf_field_build against two brute forces written here from formats/field.md
 * alone, on real meshes (tests/data through gf_param_build and
 * gf_gimage_build in memory), n = 8, every entry of the table:
 *
 *  A. The definition, step by step (§3.1 box, §3.2 samples, §3.3 triangles,
 *     §3.4 the binary32 watertight test, first hit, uv): none of libgf's
 *     field, BVH or ray-triangle code is used. The table must equal
 *     gf_field_build's bit for bit, entry by entry (and the box and the
 *     sample positions too).
 *  B. From first principles in binary64: the segment between the same
 *     (binary32) samples, d = p_j - p_i exact in binary64, tested against
 *     every triangle by signed volumes (the sign of each edge of the triangle
 *     as seen along the segment), t from the plane, first hit by t; uv by
 *     interpolating the corners' own uv with the barycentrics. It differs
 *     from the definition only by rounding, so an entry may differ from
 *     gf_field_build only where the rounding decides:
 *       - "edge": one of them misses and the other's hit lies within 1e-5
 *         (barycentric) of its triangle's border (the segment grazes an edge
 *         of the silhouette, or slips through a hole's rim);
 *       - "tie": both hit, other triangles, at t within 1e-5 of each other
 *         (the segment crosses an edge or a vertex shared by the triangles,
 *         or two layers of the surface meet there).
 *     Every other difference fails, and the counts of these two must stay
 *     within the bounds below (measured values in the comments); where both
 *     hit the same triangle, u and v must agree within 1e-5 (measured 4.5e-6,
 *     the binary32 edge functions' rounding; 1e-5 is 3e-4 of a pixel at
 *     N = 33).
 *
 * Both references are brute force: every segment against every triangle of
 * the image's mesh, with a conservative cull (blocks of 4 x 4 quads and
 * single quads whose bounds, padded by 1e-3 of the box, the segment's line
 * misses) that is checked against no cull on every 13th row. */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/field.h"
#include "gf/gimage.h"
#include "gf/io.h"
#include "gf/mesh.h"
#include "gf/param.h"
#include "test_support.h"

#define FIELD_N 8
#define BLOCK 4

/* ---- The geometry image's mesh and its cull --------------------------------- */

typedef struct mesh {
  const gf_gimage *g;
  uint32_t N, nb; /* image side; blocks of BLOCK x BLOCK quads per side */
  double *qlo, *qhi; /* per quad (y (N-1) + x): bounds, padded */
  double *blo, *bhi; /* per block */
} mesh;

static void mesh_init(mesh *m, const gf_gimage *g, double pad) {
  m->g = g;
  m->N = g->size;
  uint32_t q = m->N - 1;
  m->nb = (q + BLOCK - 1) / BLOCK;
  m->qlo = malloc(sizeof(double) * 3 * q * q);
  m->qhi = malloc(sizeof(double) * 3 * q * q);
  m->blo = malloc(sizeof(double) * 3 * m->nb * m->nb);
  m->bhi = malloc(sizeof(double) * 3 * m->nb * m->nb);
  for (uint32_t b = 0; b < 3 * m->nb * m->nb; b++) {
    m->blo[b] = INFINITY;
    m->bhi[b] = -INFINITY;
  }
  for (uint32_t y = 0; y < q; y++)
    for (uint32_t x = 0; x < q; x++) {
      size_t qi = (size_t)y * q + x, bi = (size_t)(y / BLOCK) * m->nb + x / BLOCK;
      for (int k = 0; k < 3; k++) {
        double lo = INFINITY, hi = -INFINITY;
        for (int c = 0; c < 4; c++) {
          double v = g->positions[3 * ((size_t)(y + c / 2) * m->N + x + c % 2) + k];
          lo = fmin(lo, v);
          hi = fmax(hi, v);
        }
        m->qlo[3 * qi + k] = lo - pad;
        m->qhi[3 * qi + k] = hi + pad;
        m->blo[3 * bi + k] = fmin(m->blo[3 * bi + k], lo - pad);
        m->bhi[3 * bi + k] = fmax(m->bhi[3 * bi + k], hi + pad);
      }
    }
}

static void mesh_free(mesh *m) {
  free(m->qlo);
  free(m->qhi);
  free(m->blo);
  free(m->bhi);
}

/* Whether o + t d, t in [-0.01, 1.01], can meet the box [lo, hi] (binary64;
 * the box is padded far beyond either test's rounding). */
static int segment_meets(const double o[3], const double d[3], const double *lo, const double *hi) {
  double t0 = -0.01, t1 = 1.01;
  for (int k = 0; k < 3; k++) {
    if (d[k] == 0) {
      if (o[k] < lo[k] || o[k] > hi[k])
        return 0;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) {
      double s = a;
      a = b;
      b = s;
    }
    t0 = fmax(t0, a);
    t1 = fmin(t1, b);
    if (t0 > t1)
      return 0;
  }
  return 1;
}

/* Corner c (0 p00, 1 p10, 2 p11, 3 p01) of quad (x, y) and its pixel. */
static const float *corner(const mesh *m, uint32_t x, uint32_t y, int c, uint32_t px[2]) {
  static const int dx[4] = {0, 1, 1, 0}, dy[4] = {0, 0, 1, 1};
  px[0] = x + (uint32_t)dx[c];
  px[1] = y + (uint32_t)dy[c];
  return &m->g->positions[3 * ((size_t)px[1] * m->N + px[0])];
}
/* §3.3: triangle q = 0 is (p00, p10, p11), q = 1 is (p00, p11, p01). */
static const int tri_corners[2][3] = {{0, 1, 2}, {0, 2, 3}};

/* ---- A: the definition, §3.4 in binary32 ------------------------------------ */

typedef struct hit {
  int found;
  double t;     /* A: the binary32 t widened; B: binary64 */
  uint32_t tri; /* 2 (y (N-1) + x) + q */
  double l[3];  /* barycentrics of the three corners (B: for the edge rule) */
  float uv[2];
} hit;

typedef struct seg32 {
  float o[3];
  int kx, ky, kz;
  float Sx, Sy, Sz;
} seg32;

static void seg32_setup(seg32 *s, const float o[3], const float d[3]) {
  memcpy(s->o, o, sizeof s->o);
  int kz = 0;
  for (int k = 1; k < 3; k++)
    if (fabsf(d[k]) > fabsf(d[kz]))
      kz = k; /* strictly larger: the lowest axis among equals */
  s->kz = kz;
  s->kx = (kz + 1) % 3;
  s->ky = (s->kx + 1) % 3;
  s->Sx = d[s->kx] / d[kz];
  s->Sy = d[s->ky] / d[kz];
  s->Sz = 1.0f / d[kz];
}

/* Steps 2 to 5 for one triangle: 1 and t, beta, gamma on a hit. */
static int tri32(const seg32 *s, const float *A, const float *B, const float *C, float *t, float *beta,
                 float *gamma) {
  float a[3], b[3], c[3];
  for (int k = 0; k < 3; k++) {
    a[k] = A[k] - s->o[k];
    b[k] = B[k] - s->o[k];
    c[k] = C[k] - s->o[k];
  }
  float Ax = a[s->kx] - s->Sx * a[s->kz], Ay = a[s->ky] - s->Sy * a[s->kz];
  float Bx = b[s->kx] - s->Sx * b[s->kz], By = b[s->ky] - s->Sy * b[s->kz];
  float Cx = c[s->kx] - s->Sx * c[s->kz], Cy = c[s->ky] - s->Sy * c[s->kz];
  float U = Cx * By - Cy * Bx, V = Ax * Cy - Ay * Cx, W = Bx * Ay - By * Ax;
  if (U == 0 || V == 0 || W == 0) {
    U = (float)((double)Cx * By - (double)Cy * Bx);
    V = (float)((double)Ax * Cy - (double)Ay * Cx);
    W = (float)((double)Bx * Ay - (double)By * Ax);
  }
  if ((U < 0 || V < 0 || W < 0) && (U > 0 || V > 0 || W > 0))
    return 0;
  float det = U + V + W;
  if (det == 0)
    return 0;
  float Az = s->Sz * a[s->kz], Bz = s->Sz * b[s->kz], Cz = s->Sz * c[s->kz];
  float T = U * Az + V * Bz + W * Cz;
  float tt = T / det;
  if (!(tt > 0 && tt <= 1))
    return 0;
  *t = tt;
  *beta = V / det;
  *gamma = W / det;
  return 1;
}

static void quad_a(const mesh *m, const seg32 *s, uint32_t x, uint32_t y, hit *h) {
  for (int q = 0; q < 2; q++) {
    uint32_t px[2];
    const float *P[3];
    for (int c = 0; c < 3; c++)
      P[c] = corner(m, x, y, tri_corners[q][c], px);
    float t, be, ga;
    if (!tri32(s, P[0], P[1], P[2], &t, &be, &ga))
      continue;
    uint32_t k = 2 * (y * (m->N - 1) + x) + (uint32_t)q;
    if (h->found && ((double)t > h->t || ((double)t == h->t && k > h->tri)))
      continue;
    h->found = 1;
    h->t = t;
    h->tri = k;
    double X, Y, bb = be, gg = ga;
    if (q == 0) {
      X = x + (bb + gg);
      Y = y + gg;
    } else {
      X = x + bb;
      Y = y + (bb + gg);
    }
    double M = m->N - 1;
    h->uv[0] = (float)fmin(fmax(X / M, 0), 1);
    h->uv[1] = (float)fmin(fmax(Y / M, 0), 1);
  }
}

/* ---- B: binary64 from first principles --------------------------------------- */

/* det [a b c] */
static double det3(const double a[3], const double b[3], const double c[3]) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
         a[2] * (b[0] * c[1] - b[1] * c[0]);
}

static void quad_b(const mesh *m, const double o[3], const double d[3], uint32_t x, uint32_t y,
                   hit *h) {
  for (int q = 0; q < 2; q++) {
    uint32_t px[3][2];
    double P[3][3];
    for (int c = 0; c < 3; c++) {
      const float *p = corner(m, x, y, tri_corners[q][c], px[c]);
      for (int k = 0; k < 3; k++)
        P[c][k] = (double)p[k] - o[k];
    }
    /* The segment's line passes the triangle's edge (P1, P2) on the side of
     * P0 when det[P1 P2 d] has the sign of the others: the weights of the
     * corners are those volumes, normalized. */
    double w[3] = {det3(P[1], P[2], d), det3(P[2], P[0], d), det3(P[0], P[1], d)};
    int neg = w[0] < 0 || w[1] < 0 || w[2] < 0, pos = w[0] > 0 || w[1] > 0 || w[2] > 0;
    if (neg && pos)
      continue;
    double sum = w[0] + w[1] + w[2];
    if (sum == 0)
      continue;
    /* The plane through the corners: n . (o + t d - P0) = 0 in o's frame. */
    double e1[3], e2[3], nrm[3];
    for (int k = 0; k < 3; k++) {
      e1[k] = P[1][k] - P[0][k];
      e2[k] = P[2][k] - P[0][k];
    }
    nrm[0] = e1[1] * e2[2] - e1[2] * e2[1];
    nrm[1] = e1[2] * e2[0] - e1[0] * e2[2];
    nrm[2] = e1[0] * e2[1] - e1[1] * e2[0];
    double nd = nrm[0] * d[0] + nrm[1] * d[1] + nrm[2] * d[2];
    if (nd == 0)
      continue;
    double t = (nrm[0] * P[0][0] + nrm[1] * P[0][1] + nrm[2] * P[0][2]) / nd;
    if (!(t > 0 && t <= 1))
      continue;
    uint32_t k = 2 * (y * (m->N - 1) + x) + (uint32_t)q;
    if (h->found && (t > h->t || (t == h->t && k > h->tri)))
      continue;
    h->found = 1;
    h->t = t;
    h->tri = k;
    double u = 0, v = 0, M = m->N - 1;
    for (int c = 0; c < 3; c++) {
      h->l[c] = w[c] / sum;
      u += h->l[c] * (px[c][0] / M);
      v += h->l[c] * (px[c][1] / M);
    }
    h->uv[0] = (float)fmin(fmax(u, 0), 1);
    h->uv[1] = (float)fmin(fmax(v, 0), 1);
  }
}

/* The smallest binary64 weight (in absolute value) of the segment's line
 * against triangle k: its distance from the triangle's border, as a
 * barycentric. */
static double border_weight(const mesh *m, const float pi[3], const float pj[3], uint32_t k) {
  uint32_t qi = k / 2, x = qi % (m->N - 1), y = qi / (m->N - 1), px[2];
  int q = (int)(k % 2);
  double P[3][3], d[3];
  for (int c = 0; c < 3; c++) {
    const float *p = corner(m, x, y, tri_corners[q][c], px);
    for (int a = 0; a < 3; a++)
      P[c][a] = (double)p[a] - pi[a];
  }
  for (int a = 0; a < 3; a++)
    d[a] = (double)pj[a] - pi[a];
  double w[3] = {det3(P[1], P[2], d), det3(P[2], P[0], d), det3(P[0], P[1], d)};
  double sum = w[0] + w[1] + w[2];
  if (sum == 0)
    return 0;
  return fmin(fabs(w[0] / sum), fmin(fabs(w[1] / sum), fabs(w[2] / sum)));
}

/* ---- The brute force over the whole mesh --------------------------------------- */

static void trace(const mesh *m, const float pi[3], const float pj[3], int cull, hit *ha, hit *hb) {
  float d32[3];
  double o[3], d[3];
  for (int k = 0; k < 3; k++) {
    d32[k] = pj[k] - pi[k]; /* §3.4: d = p_j (-) p_i in binary32 */
    o[k] = pi[k];
    d[k] = (double)pj[k] - pi[k]; /* exact */
  }
  seg32 s;
  seg32_setup(&s, pi, d32);
  memset(ha, 0, sizeof *ha);
  memset(hb, 0, sizeof *hb);
  uint32_t q = m->N - 1;
  for (uint32_t by = 0; by < m->nb; by++)
    for (uint32_t bx = 0; bx < m->nb; bx++) {
      size_t bi = (size_t)by * m->nb + bx;
      if (cull && !segment_meets(o, d, &m->blo[3 * bi], &m->bhi[3 * bi]))
        continue;
      for (uint32_t y = by * BLOCK; y < q && y < (by + 1) * BLOCK; y++)
        for (uint32_t x = bx * BLOCK; x < q && x < (bx + 1) * BLOCK; x++) {
          size_t qi = (size_t)y * q + x;
          if (cull && !segment_meets(o, d, &m->qlo[3 * qi], &m->qhi[3 * qi]))
            continue;
          quad_a(m, &s, x, y, ha);
          quad_b(m, o, d, x, y, hb);
        }
    }
}

/* §3.1: the padded box, rounded outward to binary32. */
static void ref_box(const gf_gimage *g, float lo[3], float hi[3]) {
  float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
  size_t px = (size_t)g->size * g->size;
  for (size_t i = 0; i < px; i++)
    for (int k = 0; k < 3; k++) {
      mn[k] = fminf(mn[k], g->positions[3 * i + k]);
      mx[k] = fmaxf(mx[k], g->positions[3 * i + k]);
    }
  double L = 0;
  for (int k = 0; k < 3; k++)
    L = fmax(L, (double)mx[k] - mn[k]);
  double margin = 0.01 * L;
  for (int k = 0; k < 3; k++) {
    double a = mn[k] - margin, b = mx[k] + margin;
    float fa = (float)a, fb = (float)b;
    if ((double)fa > a)
      fa = nextafterf(fa, -INFINITY);
    if ((double)fb < b)
      fb = nextafterf(fb, INFINITY);
    lo[k] = fa;
    hi[k] = fb;
  }
}

/* §3.2: sample i. */
static void ref_sample(uint32_t n, const float lo[3], const float hi[3], uint32_t i, float p[3]) {
  uint32_t f = i / (n * n), r = i % (n * n) / n, c = i % n;
  int a = (int)(f / 2), b0 = a == 0 ? 1 : 0, b1 = a == 2 ? 1 : 2;
  p[a] = (f % 2) ? hi[a] : lo[a];
  const int axis[2] = {b0, b1};
  const uint32_t cell[2] = {c, r};
  for (int s = 0; s < 2; s++) {
    int b = axis[s];
    double frac = (2.0 * cell[s] + 1) / (2.0 * n);
    p[b] = (float)((double)lo[b] + frac * ((double)hi[b] - (double)lo[b]));
  }
}

static int bits_equal(float a, float b) {
  return memcmp(&a, &b, sizeof a) == 0;
}

typedef struct counts {
  size_t entries, hits_a, hits_b, a_differs, samples_differ, cull_differs, edge, tie, other, same_tri;
  double max_uv_err;
} counts;

static gf_gimage *gimage_of(const char *file, uint32_t N) {
  gf_error err = {0};
  gf_mesh *m = NULL, *uv = NULL;
  gf_gimage *g = NULL;
  CHECK_OK(gf_mesh_read(gf_test_path(GF_TEST_DATA, file), NULL, &m, &err), &err);
  if (!m)
    return NULL;
  gf_param_options po = {0};
  po.threads = 2;
  gf_param_report rep;
  CHECK_OK(gf_param_build(m, &po, &uv, NULL, &rep, &err), &err);
  if (uv) {
    gf_gimage_options go = {0};
    go.size = N;
    go.threads = 2;
    CHECK_OK(gf_gimage_build(uv, &go, &g, NULL, &err), &err);
  }
  gf_mesh_free(uv);
  gf_mesh_free(m);
  return g;
}

/* Bounds: the measured count of each kind (release and sanitizer builds
 * alike), the allowed count. */
typedef struct expect {
  const char *file;
  uint32_t N;
  size_t edge_max, tie_max;
} expect;

static void test_mesh(const expect *e) {
  gf_gimage *g = gimage_of(e->file, e->N);
  CHECK(g != NULL);
  if (!g)
    return;
  gf_field_options fo = {0};
  fo.n = FIELD_N;
  fo.threads = 2;
  gf_field *f = NULL;
  gf_field_report st;
  gf_error err = {0};
  CHECK_OK(gf_field_build(g, &fo, &f, &st, &err), &err);
  if (!f) {
    gf_gimage_free(g);
    return;
  }
  const uint32_t n = FIELD_N, S = 6 * n * n, nn = n * n;
  counts c = {0};
  float lo[3], hi[3];
  ref_box(g, lo, hi);
  int box_same = 1;
  for (int k = 0; k < 3; k++)
    box_same &= bits_equal(lo[k], f->box_min[k]) && bits_equal(hi[k], f->box_max[k]);
  CHECK(box_same);
  float *P = malloc(sizeof(float) * 3 * S);
  for (uint32_t i = 0; i < S; i++) {
    float q[3];
    ref_sample(n, lo, hi, i, &P[3 * i]);
    gf_field_sample_position(n, f->box_min, f->box_max, i, q);
    for (int k = 0; k < 3; k++)
      c.samples_differ += !bits_equal(q[k], P[3 * i + k]);
  }
  double L = 0;
  for (int k = 0; k < 3; k++)
    L = fmax(L, (double)hi[k] - lo[k]);
  mesh m;
  mesh_init(&m, g, 1e-3 * L);
  for (uint32_t i = 0; i < S; i++)
    for (uint32_t j = 0; j < S; j++) {
      const float *lib = gf_field_entry(f, i, j);
      c.entries++;
      hit ha = {0}, hb = {0};
      if (i / nn != j / nn) {
        trace(&m, &P[3 * i], &P[3 * j], 1, &ha, &hb);
        if (i % 13 == 0) {
          hit ua, ub;
          trace(&m, &P[3 * i], &P[3 * j], 0, &ua, &ub);
          c.cull_differs += ua.found != ha.found || ub.found != hb.found ||
                            (ha.found && (ua.tri != ha.tri || ua.t != ha.t)) ||
                            (hb.found && (ub.tri != hb.tri || ub.t != hb.t));
        }
      }
      float au = ha.found ? ha.uv[0] : -1.0f, av = ha.found ? ha.uv[1] : -1.0f;
      if (!bits_equal(au, lib[0]) || !bits_equal(av, lib[1])) {
        if (c.a_differs < 5)
          printf("  %s (%u, %u): definition %.9g %.9g, gf_field_build %.9g %.9g\n", e->file, i, j, au,
                 av, lib[0], lib[1]);
        c.a_differs++;
      }
      c.hits_a += ha.found;
      c.hits_b += hb.found;
      /* B against the library, through A (equal to it) for the triangle. */
      if (!ha.found && !hb.found)
        continue;
      if (ha.found && hb.found && ha.tri == hb.tri) {
        c.same_tri++;
        double du = fabs((double)hb.uv[0] - lib[0]), dv = fabs((double)hb.uv[1] - lib[1]);
        c.max_uv_err = fmax(c.max_uv_err, fmax(du, dv));
        continue;
      }
      if (ha.found && hb.found && fabs(ha.t - hb.t) <= 1e-5) {
        if (c.tie < 3)
          printf("  %s (%u, %u): tie: definition triangle %u t %.9g (border %.2g), binary64 "
                 "triangle %u t %.9g (border %.2g)\n",
                 e->file, i, j, ha.tri, ha.t, border_weight(&m, &P[3 * i], &P[3 * j], ha.tri),
                 hb.tri, hb.t, border_weight(&m, &P[3 * i], &P[3 * j], hb.tri));
        c.tie++;
        continue;
      }
      /* One of them misses, or they hit different triangles at different t:
       * the hit the other did not see (the nearer one) must be on its
       * triangle's border. */
      const hit *near_hit = !hb.found ? &ha : !ha.found ? &hb : ha.t < hb.t ? &ha : &hb;
      if (border_weight(&m, &P[3 * i], &P[3 * j], near_hit->tri) <= 1e-5) {
        c.edge++;
        continue;
      }
      if (c.other < 5)
        printf("  %s (%u, %u): unexplained: definition %d tri %u t %.9g, binary64 %d tri %u t %.9g\n",
               e->file, i, j, ha.found, ha.tri, ha.t, hb.found, hb.tri, hb.t);
      c.other++;
    }
  printf("%s: N %u, n %u, %zu entries, %zu hits (gf_field_build %llu); definition differs %zu; "
         "binary64: %zu hits, same triangle %zu (max |uv| diff %.3g), edge %zu, tie %zu, "
         "unexplained %zu; cull differs %zu\n",
         e->file, e->N, n, c.entries, c.hits_a, (unsigned long long)st.hits, c.a_differs, c.hits_b,
         c.same_tri, c.max_uv_err, c.edge, c.tie, c.other, c.cull_differs);
  CHECK_INT(c.entries, (size_t)S * S);
  CHECK_INT(c.samples_differ, 0);
  CHECK_INT(c.a_differs, 0);
  CHECK_INT(c.hits_a, st.hits);
  CHECK_INT(c.cull_differs, 0);
  CHECK_INT(c.other, 0);
  CHECK(c.edge <= e->edge_max);
  CHECK(c.tie <= e->tie_max);
  CHECK(c.max_uv_err <= 1e-5);
  /* A real surface: a good share of the entries hit. */
  CHECK(c.hits_a > (size_t)S * S / 5);
  mesh_free(&m);
  free(P);
  gf_field_free(f);
  gf_gimage_free(g);
}

int main(void) {
  static const expect meshes[] = {
      /* Measured (release and sanitizer builds): edge 0, tie 0, max uv
       * difference 4.5e-6 (spot), 8.3e-7 (bob), 2.5e-6 (mask), and the
       * mask's 2 ties: folds of its image near the holes, where two
       * triangles cover one point (t equal within 5e-8). */
      {"closed-spot.obj", 33, 2, 2},
      {"genus-bob.obj", 33, 2, 2},
      {"holes-face-mask.off", 33, 2, 6},
  };
  for (size_t k = 0; k < sizeof meshes / sizeof meshes[0]; k++)
    test_mesh(&meshes[k]);
  return gf_test_finish("test_field_brute");
}
