/* The watertight ray-triangle test (Woop, Benthin and Wald 2013): its
 * double-precision fallback and the public single-triangle call. The test
 * itself is inline in ray_triangle.h; the reasons for single precision are
 * given there. */
#include "ray_triangle.h"
#include "gf/bvh.h"

void rt_edges_double(float ax, float ay, float bx, float by, float cx, float cy, float *u, float *v,
                     float *w) {
  /* A product of two floats is exact in double, so each difference is
   * rounded once and its sign is the exact sign of the edge function of the
   * transformed vertices; rounding back to float keeps the sign (or, below
   * float's range, gives zero, which counts as on the edge for both
   * neighbours: a double hit, never a gap). */
  *u = (float)((double)cx * (double)by - (double)cy * (double)bx);
  *v = (float)((double)ax * (double)cy - (double)ay * (double)cx);
  *w = (float)((double)bx * (double)ay - (double)by * (double)ax);
}

int gf_ray_triangle(const gf_ray *ray, const float p0[3], const float p1[3], const float p2[3],
                    float *t, float *u, float *v) {
  rt_ray r;
  if (!rt_ray_setup(&r, ray->org, ray->dir))
    return 0;
  return rt_intersect(&r, p0, p1, p2, ray->tmin, ray->tmax, t, u, v);
}
