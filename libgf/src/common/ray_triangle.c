/* The watertight ray-triangle test (Woop, Benthin and Wald 2013): its
 * double-precision fallback. The test itself is inline in ray_triangle.h;
 * the reasons for single precision are given there. */
#include "common/ray_triangle.h"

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
