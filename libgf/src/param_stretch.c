/* gf's area-balancing map onto the square: stretch-minimizing reweighting.
 *
 * Following Yoshizawa, Belyaev and Seidel, "A fast and simple
 * stretch-minimizing mesh parameterization" (SMI 2004): solve a convex
 * combination map with the border fixed, measure the stretch, divide the
 * weights where the map compresses the surface (high stretch: the parts a
 * regular grid undersamples) and solve again, keeping the iterate with the
 * lowest L2 stretch of Sander et al. (2001), the measure that predicts the
 * sampling error of a geometry image.
 *
 * Unlike the paper's per-vertex division, the weights stay symmetric: edge
 * weight = cotangent weight clamped to a small positive floor (nearly the
 * conformal map, but positive), divided by the area-weighted L2 stretch of
 * the edge's triangles. Symmetric positive weights with a convex border give
 * a bijective map (Tutte, Floater) and a symmetric positive definite system,
 * which a sparse Cholesky (LDLT) factorization solves several times faster
 * than LU; the pattern is analyzed once for all iterations. */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <stdio.h>
#include <time.h>

#include "param_cgal.h"
#include "param_internal.h"

/* Cotangent weights below this are raised to it: a conformal map's negative
 * weights are what makes it flip on obtuse triangles. */
#define COT_FLOOR 0.01
/* Exponent of the stretch division per iteration. */
#define ETA (getenv("PM_ETA") ? atof(getenv("PM_ETA")) : 1.0)
#define DEFAULT_ITERATIONS 12

static double cot_at(const double *o, const double *a, const double *b) {
  double u[3] = {a[0] - o[0], a[1] - o[1], a[2] - o[2]};
  double v[3] = {b[0] - o[0], b[1] - o[1], b[2] - o[2]};
  double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
         z = u[0] * v[1] - u[1] * v[0];
  double s = sqrt(x * x + y * y + z * z);
  return s > 0 ? (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / s : 0;
}

typedef struct entry {
  uint32_t col, edge;
} entry;

static int entry_cmp(const void *pa, const void *pb) {
  const entry *a = pa, *b = pb;
  return (a->col > b->col) - (a->col < b->col);
}

gf_status pm_stretch_map(const pm_mesh *m, const uint8_t *fixed, int iterations, double *uv,
                         int *iterations_run, gf_error *err) {
  gf_status s = GF_OK;
  pm_edges e = {0};
  uint32_t nv = m->nv, nf = m->nf, ni = 0;
  uint32_t *idx = NULL, *rowptr = NULL, *cols = NULL, *slot_edge = NULL, *diag = NULL;
  double *base = NULL, *factor = NULL, *values = NULL, *b = NULL, *x = NULL, *best = NULL;
  double *face_l2 = NULL, *face_a3 = NULL;
  pm_lsolver *solver = NULL;
  if (iterations <= 0) iterations = DEFAULT_ITERATIONS;
  *iterations_run = 0;
  s = pm_edges_build(m, &e, err);
  if (s) return s;
  idx = malloc(((size_t)nv + 1) * sizeof *idx);
  base = calloc((size_t)e.count + 1, sizeof *base);
  factor = malloc(((size_t)e.count + 1) * sizeof *factor);
  face_l2 = malloc(((size_t)nf + 1) * sizeof *face_l2);
  face_a3 = malloc(((size_t)nf + 1) * sizeof *face_a3);
  best = malloc(2 * ((size_t)nv + 1) * sizeof *best);
  if (!idx || !base || !factor || !face_l2 || !face_a3 || !best) goto nomem;
  for (uint32_t v = 0; v < nv; v++) idx[v] = fixed[v] ? PM_NONE : ni++;
  /* Clamped cotangent weights: half the sum over the edge's triangles. */
  for (size_t h = 0; h < 3 * (size_t)nf; h++) {
    const double *o = m->pos + 3 * (size_t)m->faces[pm_prev((uint32_t)h)];
    const double *a = m->pos + 3 * (size_t)m->faces[h];
    const double *c = m->pos + 3 * (size_t)m->faces[pm_next((uint32_t)h)];
    base[e.edge_of[h]] += 0.5 * cot_at(o, a, c);
  }
  for (uint32_t i = 0; i < e.count; i++) {
    if (!(base[i] > COT_FLOOR)) base[i] = COT_FLOOR;
    factor[i] = 1;
  }
  for (uint32_t f = 0; f < nf; f++) {
    const double *p = m->pos + 3 * (size_t)m->faces[3 * f];
    const double *q = m->pos + 3 * (size_t)m->faces[3 * f + 1];
    const double *r = m->pos + 3 * (size_t)m->faces[3 * f + 2];
    double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
    double v[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
    double cx = u[1] * v[2] - u[2] * v[1], cy = u[2] * v[0] - u[0] * v[2],
           cz = u[0] * v[1] - u[1] * v[0];
    face_a3[f] = 0.5 * sqrt(cx * cx + cy * cy + cz * cz);
  }
  if (ni == 0) goto done; /* nothing inside the border */
  /* The interior system's pattern: one row per interior vertex. */
  rowptr = malloc(((size_t)ni + 1) * sizeof *rowptr);
  diag = malloc((size_t)ni * sizeof *diag);
  if (!rowptr || !diag) goto nomem;
  rowptr[0] = 0;
  for (uint32_t v = 0, r = 0; v < nv; v++) {
    if (idx[v] == PM_NONE) continue;
    uint32_t count = 1;
    for (uint32_t k = e.adj_start[v]; k < e.adj_start[v + 1]; k++)
      if (idx[e.adj_other[k]] != PM_NONE) count++;
    rowptr[r + 1] = rowptr[r] + count;
    r++;
  }
  cols = malloc((size_t)rowptr[ni] * sizeof *cols);
  slot_edge = malloc((size_t)rowptr[ni] * sizeof *slot_edge);
  values = malloc((size_t)rowptr[ni] * sizeof *values);
  b = malloc(2 * (size_t)ni * sizeof *b);
  x = malloc(2 * (size_t)ni * sizeof *x);
  if (!cols || !slot_edge || !values || !b || !x) goto nomem;
  {
    entry *row = malloc(((size_t)e.count + 1) * sizeof *row);
    if (!row) goto nomem;
    for (uint32_t v = 0; v < nv; v++) {
      uint32_t r = idx[v];
      if (r == PM_NONE) continue;
      uint32_t n = 0;
      row[n].col = r, row[n++].edge = PM_NONE;
      for (uint32_t k = e.adj_start[v]; k < e.adj_start[v + 1]; k++) {
        uint32_t j = idx[e.adj_other[k]];
        if (j != PM_NONE) row[n].col = j, row[n++].edge = e.adj_edge[k];
      }
      qsort(row, n, sizeof *row, entry_cmp);
      for (uint32_t k = 0; k < n; k++) {
        cols[rowptr[r] + k] = row[k].col;
        slot_edge[rowptr[r] + k] = row[k].edge;
        if (row[k].edge == PM_NONE) diag[r] = rowptr[r] + k;
      }
    }
    free(row);
  }
  solver = pm_lsolver_create(ni, rowptr, cols, 1);
  if (!solver) goto nomem;

  double best_l2 = INFINITY;
  int stale = 0;
  for (int it = 0; it < iterations; it++) {
    /* Assemble: rows sum the weights of all neighbours, border ones go right. */
    for (uint32_t k = 0; k < rowptr[ni]; k++)
      values[k] = slot_edge[k] == PM_NONE ? 0 : -base[slot_edge[k]] * factor[slot_edge[k]];
    memset(b, 0, 2 * (size_t)ni * sizeof *b);
    for (uint32_t v = 0; v < nv; v++) {
      uint32_t r = idx[v];
      if (r == PM_NONE) continue;
      double sum = 0;
      for (uint32_t k = e.adj_start[v]; k < e.adj_start[v + 1]; k++) {
        uint32_t ed = e.adj_edge[k], w = e.adj_other[k];
        double wt = base[ed] * factor[ed];
        sum += wt;
        if (idx[w] == PM_NONE) {
          b[r] += wt * uv[2 * (size_t)w];
          b[ni + r] += wt * uv[2 * (size_t)w + 1];
        }
      }
      values[diag[r]] = sum;
    }
    struct timespec T0, T1; clock_gettime(CLOCK_MONOTONIC, &T0);
    int bad_solve = pm_lsolver_solve(solver, values, b, x);
    clock_gettime(CLOCK_MONOTONIC, &T1);
    if (getenv("PM_DEBUG")) fprintf(stderr, "it %d solve %.3f s\n", it, (T1.tv_sec - T0.tv_sec) + 1e-9 * (T1.tv_nsec - T0.tv_nsec));
    if (bad_solve) {
      s = gf_error_set(err, GF_ERR_NUMERIC, "the sparse solver failed on %u unknowns", ni);
      goto fail;
    }
    for (uint32_t v = 0; v < nv; v++)
      if (idx[v] != PM_NONE) {
        uv[2 * (size_t)v] = x[idx[v]];
        uv[2 * (size_t)v + 1] = x[ni + idx[v]];
      }
    *iterations_run = it + 1;
    /* L2 stretch per face, normalized to an area-preserving scale. */
    double a3 = 0, auv = 0, l2 = 0;
    for (uint32_t f = 0; f < nf; f++) {
      const uint32_t *F = m->faces + 3 * (size_t)f;
      double big, small;
      double area = pm_triangle_stretch(m->pos + 3 * (size_t)F[0], m->pos + 3 * (size_t)F[1],
                                        m->pos + 3 * (size_t)F[2], uv + 2 * (size_t)F[0],
                                        uv + 2 * (size_t)F[1], uv + 2 * (size_t)F[2], &big,
                                        &small);
      face_l2[f] = area > 0 ? sqrt(0.5 * (big * big + small * small)) : INFINITY;
      a3 += face_a3[f];
      auv += fabs(area);
      l2 += face_a3[f] * face_l2[f] * face_l2[f];
    }
    double scale = a3 > 0 ? sqrt(auv / a3) : 1;
    double total = a3 > 0 ? sqrt(l2 / a3) * scale : INFINITY;
    if (!isfinite(total)) total = INFINITY;
    if (getenv("PM_DEBUG")) fprintf(stderr, "it %d l2 %.5f\n", it, total);
    if (total < best_l2 * (1 - 1e-3)) {
      stale = 0;
    } else if (++stale >= 2) {
      if (total < best_l2) memcpy(best, uv, 2 * (size_t)nv * sizeof *best), best_l2 = total;
      break;
    }
    if (total < best_l2) {
      best_l2 = total;
      memcpy(best, uv, 2 * (size_t)nv * sizeof *best);
    }
    if (it + 1 == iterations) break;
    /* Divide each edge's weight by the stretch of its triangles. */
    for (uint32_t i = 0; i < e.count; i++) {
      uint32_t h = e.edge_h[i];
      int32_t t = m->twin[h];
      double wsum = face_a3[h / 3], ssum = face_a3[h / 3] * face_l2[h / 3];
      if (t >= 0) {
        wsum += face_a3[(uint32_t)t / 3];
        ssum += face_a3[(uint32_t)t / 3] * face_l2[(uint32_t)t / 3];
      }
      double sigma = wsum > 0 ? ssum / wsum * scale : 1;
      if (!(sigma > 1e-6)) sigma = 1e-6;
      if (sigma > 1e6) sigma = 1e6;
      factor[i] /= pow(sigma, ETA);
    }
    /* Keep the factors in a comfortable range: only ratios matter. */
    double fmax = 0;
    for (uint32_t i = 0; i < e.count; i++)
      if (factor[i] > fmax) fmax = factor[i];
    for (uint32_t i = 0; i < e.count; i++) {
      factor[i] /= fmax;
      if (factor[i] < 1e-12) factor[i] = 1e-12;
    }
  }
  if (isfinite(best_l2)) memcpy(uv, best, 2 * (size_t)nv * sizeof *best);
  goto done;
nomem:
  s = gf_error_set(err, GF_ERR_NOMEM, "out of memory for the stretch-minimizing map of %u faces",
                   nf);
fail:
done:
  pm_lsolver_free(solver);
  pm_edges_free(&e);
  free(idx);
  free(rowptr);
  free(cols);
  free(slot_edge);
  free(diag);
  free(base);
  free(factor);
  free(values);
  free(b);
  free(x);
  free(best);
  free(face_l2);
  free(face_a3);
  return s;
}
