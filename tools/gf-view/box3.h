/* Axis-aligned float boxes for gf-view's two BVH builders (the reference's
 * and the BVH shader's): empty, grown by a box, surface measure for SAH. */
#ifndef GFV_BOX3_H
#define GFV_BOX3_H

#include <float.h>

static inline void box_empty(float lo[3], float hi[3]) {
  for (int i = 0; i < 3; i++)
    lo[i] = FLT_MAX, hi[i] = -FLT_MAX;
}

static inline void box_grow(float lo[3], float hi[3], const float plo[3], const float phi[3]) {
  for (int i = 0; i < 3; i++) {
    lo[i] = plo[i] < lo[i] ? plo[i] : lo[i];
    hi[i] = phi[i] > hi[i] ? phi[i] : hi[i];
  }
}

/* Half the surface area (what SAH compares); 0 for an empty box. */
static inline double box_area(const float lo[3], const float hi[3]) {
  double d[3];
  for (int i = 0; i < 3; i++)
    d[i] = hi[i] > lo[i] ? (double)hi[i] - lo[i] : 0.0;
  return d[0] * d[1] + d[1] * d[2] + d[2] * d[0];
}

#endif
