/* Flips and distortion of a uv map (gf_param_measure), and the exact
 * orientation predicate every flip check in gf uses.
 *
 * Orientation: the determinant in double with Shewchuk's static error bound
 * ("Adaptive precision floating-point arithmetic and fast robust geometric
 * predicates", 1997); when the bound cannot certify the sign, the
 * determinant is expanded into six products, each split exactly into two
 * doubles with fma, and summed exactly as a nonoverlapping expansion (his
 * Grow-Expansion), whose most significant component has the true sign.
 *
 * Distortion, per triangle: the singular values Gamma >= gamma of the
 * Jacobian of the affine map from uv to the surface (Sander, Snyder, Gortler
 * and Hoppe, "Texture mapping progressive meshes", 2001): the quasi-conformal
 * ratio Gamma / gamma, the L2 stretch sqrt((Gamma^2 + gamma^2) / 2) and the
 * L-infinity stretch Gamma. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "param_internal.h"

static void two_sum(double a, double b, double *x, double *y) {
  double s = a + b, bv = s - a, av = s - bv;
  *x = s;
  *y = (a - av) + (b - bv);
}

static int grow_expansion(int n, double *e, double b) {
  double q = b;
  int k = 0;
  for (int i = 0; i < n; i++) {
    double qn, hh;
    two_sum(q, e[i], &qn, &hh);
    q = qn;
    if (hh != 0)
      e[k++] = hh;
  }
  if (q != 0 || k == 0)
    e[k++] = q;
  return k;
}

int pm_orient2d(const double *a, const double *b, const double *c) {
  double l = (b[0] - a[0]) * (c[1] - a[1]), r = (b[1] - a[1]) * (c[0] - a[0]);
  double det = l - r, bound = 3.3306690738754716e-16 * (fabs(l) + fabs(r));
  if (det > bound)
    return 1;
  if (-det > bound)
    return -1;
  /* det = bx cy - bx ay - ax cy - by cx + by ax + ay cx (the ax ay terms cancel) */
  const double pa[6] = {b[0], -b[0], -a[0], -b[1], b[1], a[1]};
  const double pb[6] = {c[1], a[1], c[1], c[0], a[0], c[0]};
  double e[16];
  int n = 0;
  for (int i = 0; i < 6; i++) {
    double p = pa[i] * pb[i], err = fma(pa[i], pb[i], -p);
    n = grow_expansion(n, e, p);
    n = grow_expansion(n, e, err);
  }
  double top = e[n - 1];
  return top > 0 ? 1 : top < 0 ? -1 : 0;
}

/* Singular values of the Jacobian of the map uv -> surface over one
 * triangle; returns the signed uv area (0: degenerate). */
double pm_triangle_stretch(const double *q0, const double *q1, const double *q2, const double *t0,
                           const double *t1, const double *t2, double *big, double *small) {
  double s1 = t1[0] - t0[0], v1 = t1[1] - t0[1], s2 = t2[0] - t0[0], v2 = t2[1] - t0[1];
  double A2 = s1 * v2 - s2 * v1; /* twice the uv area */
  *big = *small = 0;
  if (A2 == 0)
    return 0;
  double Ss[3], St[3];
  for (int k = 0; k < 3; k++) {
    double d1 = q1[k] - q0[k], d2 = q2[k] - q0[k];
    Ss[k] = (d1 * v2 - d2 * v1) / A2;
    St[k] = (d2 * s1 - d1 * s2) / A2;
  }
  double a = Ss[0] * Ss[0] + Ss[1] * Ss[1] + Ss[2] * Ss[2];
  double b = Ss[0] * St[0] + Ss[1] * St[1] + Ss[2] * St[2];
  double c = St[0] * St[0] + St[1] * St[1] + St[2] * St[2];
  double root = sqrt((a - c) * (a - c) + 4 * b * b);
  *big = sqrt(fmax(0.0, 0.5 * (a + c + root)));
  *small = sqrt(fmax(0.0, 0.5 * (a + c - root)));
  return 0.5 * A2;
}

static double tri_area3(const double *p, const double *q, const double *r) {
  double u[3] = {q[0] - p[0], q[1] - p[1], q[2] - p[2]};
  double v[3] = {r[0] - p[0], r[1] - p[1], r[2] - p[2]};
  double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
         z = u[0] * v[1] - u[1] * v[0];
  return 0.5 * sqrt(x * x + y * y + z * z);
}

gf_status gf_param_measure(const gf_mesh *m, gf_param_quality *q, gf_error *err) {
  if (!m || !q)
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_param_measure: NULL argument");
  memset(q, 0, sizeof *q);
  q->has_uv = m->uv != NULL;
  if (!m->uv)
    return GF_OK;
  size_t nv = m->vertex_count;
  q->uv_in_unit_square = 1;
  q->uv_min[0] = q->uv_min[1] = DBL_MAX;
  q->uv_max[0] = q->uv_max[1] = -DBL_MAX;
  double a3_total = 0, auv_total = 0;
  /* First pass: totals, counts, uv range. */
  for (size_t f = 0; f < m->face_count; f++) {
    const uint32_t *F = m->faces + 3 * f;
    if (F[0] >= nv || F[1] >= nv || F[2] >= nv)
      continue;
    q->faces++;
    for (int k = 0; k < 3; k++) {
      const double *t = m->uv + 2 * (size_t)F[k];
      for (int j = 0; j < 2; j++) {
        if (!(t[j] >= 0 && t[j] <= 1))
          q->uv_in_unit_square = 0;
        if (t[j] < q->uv_min[j])
          q->uv_min[j] = t[j];
        if (t[j] > q->uv_max[j])
          q->uv_max[j] = t[j];
      }
    }
    const double *t0 = m->uv + 2 * (size_t)F[0], *t1 = m->uv + 2 * (size_t)F[1],
                 *t2 = m->uv + 2 * (size_t)F[2];
    int o = pm_orient2d(t0, t1, t2);
    if (o < 0)
      q->flipped_triangles++;
    if (o == 0)
      q->degenerate_triangles++;
    double a3 = tri_area3(m->positions + 3 * (size_t)F[0], m->positions + 3 * (size_t)F[1],
                          m->positions + 3 * (size_t)F[2]);
    if (!(a3 > 0)) {
      q->degenerate_3d++;
      continue;
    }
    double auv = 0.5 * fabs((t1[0] - t0[0]) * (t2[1] - t0[1]) - (t2[0] - t0[0]) * (t1[1] - t0[1]));
    if (o != 0 && auv > 0) {
      a3_total += a3;
      auv_total += auv;
    }
  }
  if (!q->faces) {
    q->uv_min[0] = q->uv_min[1] = q->uv_max[0] = q->uv_max[1] = 0;
    return GF_OK;
  }
  if (!(a3_total > 0) || !(auv_total > 0))
    return GF_OK;
  double scale = sqrt(auv_total / a3_total); /* normalizes stretch to 1 for an isometry */
  double w = 0, qc_sum = 0, area_sum = 0, l2_sum = 0;
  for (size_t f = 0; f < m->face_count; f++) {
    const uint32_t *F = m->faces + 3 * f;
    if (F[0] >= nv || F[1] >= nv || F[2] >= nv)
      continue;
    const double *p0 = m->positions + 3 * (size_t)F[0], *p1 = m->positions + 3 * (size_t)F[1],
                 *p2 = m->positions + 3 * (size_t)F[2];
    const double *t0 = m->uv + 2 * (size_t)F[0], *t1 = m->uv + 2 * (size_t)F[1],
                 *t2 = m->uv + 2 * (size_t)F[2];
    double a3 = tri_area3(p0, p1, p2);
    if (!(a3 > 0) || pm_orient2d(t0, t1, t2) == 0)
      continue;
    double big, small;
    double auv = fabs(pm_triangle_stretch(p0, p1, p2, t0, t1, t2, &big, &small));
    if (!(auv > 0) || !(small > 0) || !isfinite(big))
      continue;
    double qc = big / small;
    double r = (auv / auv_total) / (a3 / a3_total), ad = r > 1 ? r : 1 / r;
    w += a3;
    qc_sum += a3 * qc;
    area_sum += a3 * ad;
    l2_sum += a3 * 0.5 * (big * big + small * small);
    if (qc > q->qc_max)
      q->qc_max = qc;
    if (ad > q->area_max)
      q->area_max = ad;
    if (big * scale > q->stretch_max)
      q->stretch_max = big * scale;
  }
  if (w > 0) {
    q->qc_mean = qc_sum / w;
    q->area_mean = area_sum / w;
    q->stretch_l2 = sqrt(l2_sum / w) * scale;
  }
  return GF_OK;
}
