/* Analytic geometry images for the field tests (test_field_util.h). */
#include "test_field_util.h"

#include <math.h>
#include <stdlib.h>

static gf_gimage *alloc(uint32_t N) {
  gf_gimage *g = NULL;
  gf_error err;
  if (gf_gimage_create(N, 0, &g, &err) != GF_OK)
    return NULL;
  return g;
}

gf_gimage *fu_sphere(uint32_t N, double bump) {
  gf_gimage *g = alloc(N);
  if (!g)
    return NULL;
  for (uint32_t y = 0; y < N; y++)
    for (uint32_t x = 0; x < N; x++) {
      /* Integer numerators: mirrored pixels get exactly negated u, v. */
      double u = (2.0 * x - (N - 1.0)) / (N - 1.0), v = (2.0 * y - (N - 1.0)) / (N - 1.0);
      double au = fabs(u), av = fabs(v), px, py, pz = 1 - au - av;
      if (pz >= 0) {
        px = u;
        py = v;
      } else {
        px = copysign(1 - av, u);
        py = copysign(1 - au, v);
      }
      double l = sqrt(px * px + py * py + pz * pz);
      px /= l, py /= l, pz /= l;
      double r = 1 + bump * sin(7 * px) * sin(5 * py) * sin(6 * pz);
      float *p = &g->positions[3 * ((size_t)y * N + x)];
      p[0] = (float)(r * px);
      p[1] = (float)(r * py);
      p[2] = (float)(r * pz);
    }
  gf_gimage_update_bounds(g);
  return g;
}

gf_gimage *fu_torus(uint32_t N, double R, double r) {
  gf_gimage *g = alloc(N);
  if (!g)
    return NULL;
  const double two_pi = 6.283185307179586;
  for (uint32_t y = 0; y < N; y++)
    for (uint32_t x = 0; x < N; x++) {
      double a = two_pi * (x % (N - 1)) / (N - 1), b = two_pi * (y % (N - 1)) / (N - 1);
      float *p = &g->positions[3 * ((size_t)y * N + x)];
      p[0] = (float)((R + r * cos(b)) * cos(a));
      p[1] = (float)((R + r * cos(b)) * sin(a));
      p[2] = (float)(r * sin(b));
    }
  gf_gimage_update_bounds(g);
  return g;
}

gf_gimage *fu_latlong(uint32_t N) {
  gf_gimage *g = alloc(N);
  if (!g)
    return NULL;
  const double pi = 3.141592653589793;
  for (uint32_t y = 0; y < N; y++)
    for (uint32_t x = 0; x < N; x++) {
      double phi = 2 * pi * (x % (N - 1)) / (N - 1), th = pi * y / (N - 1);
      float *p = &g->positions[3 * ((size_t)y * N + x)];
      if (y == 0 || y == N - 1) {
        p[0] = p[1] = 0;
        p[2] = y == 0 ? 1.0f : -1.0f;
      } else {
        p[0] = (float)(sin(th) * cos(phi));
        p[1] = (float)(sin(th) * sin(phi));
        p[2] = (float)cos(th);
      }
    }
  gf_gimage_update_bounds(g);
  return g;
}

gf_gimage *fu_sheet(uint32_t N, const float *xs, const float *ys) {
  gf_gimage *g = alloc(N);
  if (!g)
    return NULL;
  for (uint32_t y = 0; y < N; y++)
    for (uint32_t x = 0; x < N; x++) {
      float *p = &g->positions[3 * ((size_t)y * N + x)];
      p[0] = xs[x];
      p[1] = ys[y];
      p[2] = 0;
    }
  gf_gimage_update_bounds(g);
  return g;
}

void fu_point_at_uv(const gf_gimage *g, double u, double v, double p[3]) {
  const uint32_t N = g->size, m = N - 1;
  double X = u * m, Y = v * m;
  uint32_t x = X >= m ? m - 1 : (uint32_t)X, y = Y >= m ? m - 1 : (uint32_t)Y;
  double s = X - x, t = Y - y;
  const float *p00 = &g->positions[3 * ((size_t)y * N + x)], *p10 = p00 + 3;
  const float *p01 = &g->positions[3 * ((size_t)(y + 1) * N + x)], *p11 = p01 + 3;
  for (int k = 0; k < 3; k++) {
    if (s >= t) /* triangle (p00, p10, p11): weights 1-s, s-t, t */
      p[k] = (1 - s) * p00[k] + (s - t) * p10[k] + t * p11[k];
    else /* (p00, p11, p01): 1-t, s, t-s */
      p[k] = (1 - t) * p00[k] + s * p11[k] + (t - s) * p01[k];
  }
}
