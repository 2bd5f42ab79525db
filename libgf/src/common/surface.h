/* The geometry image as a surface: a 3-channel attribute of an N x N image
 * at uv, interpolated linearly on the image's triangles (gf/gimage.h: quad
 * (x, y) split along p00-p11), which is exactly the surface gf-field
 * intersects and gf-view rasterizes. Shared by the pack stage (what the uv16
 * field costs in position) and the tracer (its lookups); formats/gfp.md
 * states this interpolation as the renderer's contract. */
#ifndef GF_COMMON_SURFACE_H
#define GF_COMMON_SURFACE_H

#include <stddef.h>
#include <stdint.h>

/* The quad (x, y) that uv falls in (the last one for u or v = 1; NaN reads
 * as 0) and the position (fx, fy) in it: triangle (p00, p10, p11) when
 * fx >= fy, else (p00, p11, p01). */
static inline void gf_surface_quad(uint32_t N, double u, double v, long *qx, long *qy, double *fx,
                                   double *fy) {
  double px = u * (N - 1), py = v * (N - 1);
  double fx0 = px != px ? 0 : px, fy0 = py != py ? 0 : py;
  long x = (long)fx0, y = (long)fy0;
  if (x > (long)N - 2)
    x = (long)N - 2;
  if (y > (long)N - 2)
    y = (long)N - 2;
  if (x < 0)
    x = 0;
  if (y < 0)
    y = 0;
  *qx = x;
  *qy = y;
  *fx = fx0 - x;
  *fy = fy0 - y;
}

static inline void gf_surface_eval(const float *a, uint32_t N, double u, double v, double out[3]) {
  long x, y;
  double fx, fy;
  gf_surface_quad(N, u, v, &x, &y, &fx, &fy);
  const float *p00 = a + 3 * ((size_t)y * N + x), *p10 = p00 + 3, *p01 = p00 + 3 * (size_t)N,
              *p11 = p01 + 3;
  if (fx >= fy)
    for (int k = 0; k < 3; k++)
      out[k] = p00[k] + fx * ((double)p10[k] - p00[k]) + fy * ((double)p11[k] - p10[k]);
  else
    for (int k = 0; k < 3; k++)
      out[k] = p00[k] + fx * ((double)p11[k] - p01[k]) + fy * ((double)p01[k] - p00[k]);
}

#endif
