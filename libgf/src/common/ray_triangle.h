/* The watertight ray-triangle test (Woop, Benthin and Wald, "Watertight
 * Ray/Triangle Intersection", JCGT 2(1), 2013), inline for the BVH and the
 * field build. Private to libgf; gf_ray_triangle() in gf/bvh.h is its public
 * face.
 *
 * Why single precision: watertightness comes from the test's structure, not
 * its precision. Each vertex is moved into the ray's sheared frame by the same
 * operations whichever triangle it belongs to, an edge shared by two
 * triangles gets exactly opposite edge functions (a*b - c*d is negated exactly
 * when its operands swap), and monotone rounding keeps an edge function's sign
 * right or makes it exactly zero, where the paper's double-precision fallback
 * decides. Single precision is then as safe as double, the hit position is
 * within a few float ulps of the box (1e-7 of it, far below the field's own
 * sampling error), the geometry image is float anyway, and SIMD packets run
 * twice as many lanes. The SIMD fan test in bvh.c repeats these operations in
 * this order, lane by lane, so that both give the same bits.
 *
 * Two-sided: no winding swap (gf-field wants every crossing). Hits need
 * tmin < t <= tmax with t = T / det rounded once.
 */
#ifndef GF_RAY_TRIANGLE_H
#define GF_RAY_TRIANGLE_H

#include <math.h>

/* Bit-for-bit agreement between the scalar test, the SIMD kernels and the
 * brute-force reference needs every operation rounded on its own: no fused
 * multiply-add contraction, whatever the build's flags (C11 mode already
 * turns it off; GNU mode with -march=native would not). */
#if defined(__clang__)
#pragma STDC FP_CONTRACT OFF
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

/* A ray in the test's frame: kz is the axis of the direction's largest
 * magnitude (the lowest axis on ties), kx and ky the next two cyclically. */
typedef struct rt_ray {
  float org[3];
  int kx, ky, kz;
  float sx, sy, sz;
} rt_ray;

/* The test's axis kz for a direction (x, y, z): that of the largest
 * magnitude, the lowest on ties (the tracer's refine shears in double). */
static inline int rt_major_axis_d(double x, double y, double z) {
  const double ax = fabs(x), ay = fabs(y), az = fabs(z);
  int kz = 0;
  if (ay > ax)
    kz = 1;
  if (az > (kz == 0 ? ax : ay))
    kz = 2;
  return kz;
}

/* The same for a float direction: floats convert to double exactly, so the
 * comparisons, and kz, are those of float. Packet tracers that set up their
 * lanes themselves call this and rt_minor_axes, so that they agree bit for
 * bit with rt_ray_setup. */
static inline int rt_major_axis(float x, float y, float z) {
  return rt_major_axis_d(x, y, z);
}

/* The next two axes after kz, cyclically (keeps the frame right-handed). */
static inline void rt_minor_axes(int kz, int *kx, int *ky) {
  *kx = kz == 2 ? 0 : kz + 1;
  *ky = *kx == 2 ? 0 : *kx + 1;
}

/* Returns 0 for a direction that is zero or not finite. */
static inline int rt_ray_setup(rt_ray *r, const float org[3], const float dir[3]) {
  const int kz = rt_major_axis(dir[0], dir[1], dir[2]);
  float m = fabsf(dir[kz]);
  if (!(m > 0) || !isfinite(dir[0]) || !isfinite(dir[1]) || !isfinite(dir[2]))
    return 0;
  r->org[0] = org[0];
  r->org[1] = org[1];
  r->org[2] = org[2];
  r->kz = kz;
  rt_minor_axes(kz, &r->kx, &r->ky);
  r->sx = dir[r->kx] / dir[kz];
  r->sy = dir[r->ky] / dir[kz];
  r->sz = 1.0f / dir[kz];
  return 1;
}

/* The fallback for an edge function that came out exactly 0 in float: the
 * products of floats are exact in double, so the sign is exact (ray_triangle.c). */
void rt_edges_double(float ax, float ay, float bx, float by, float cx, float cy, float *u, float *v,
                     float *w);

/* Tests the triangle whose corners, already moved by -org, are a, b, c.
 * Returns 1 and sets *t and the barycentrics *b1, *b2 of b and c. */
static inline int rt_intersect_rel(const rt_ray *r, const float a[3], const float b[3],
                                   const float c[3], float tmin, float tmax, float *t, float *b1,
                                   float *b2) {
  const int kx = r->kx, ky = r->ky, kz = r->kz;
  const float Ax = a[kx] - r->sx * a[kz];
  const float Ay = a[ky] - r->sy * a[kz];
  const float Bx = b[kx] - r->sx * b[kz];
  const float By = b[ky] - r->sy * b[kz];
  const float Cx = c[kx] - r->sx * c[kz];
  const float Cy = c[ky] - r->sy * c[kz];
  float U = Cx * By - Cy * Bx;
  float V = Ax * Cy - Ay * Cx;
  float W = Bx * Ay - By * Ax;
  if (U == 0.0f || V == 0.0f || W == 0.0f)
    rt_edges_double(Ax, Ay, Bx, By, Cx, Cy, &U, &V, &W);
  if ((U < 0.0f || V < 0.0f || W < 0.0f) && (U > 0.0f || V > 0.0f || W > 0.0f))
    return 0;
  const float det = U + V + W;
  if (det == 0.0f)
    return 0;
  const float Az = r->sz * a[kz];
  const float Bz = r->sz * b[kz];
  const float Cz = r->sz * c[kz];
  const float T = U * Az + V * Bz + W * Cz;
  const float tt = T / det;
  if (!(tt > tmin && tt <= tmax))
    return 0;
  *t = tt;
  *b1 = V / det;
  *b2 = W / det;
  return 1;
}

/* Same for corners in world space. */
static inline int rt_intersect(const rt_ray *r, const float p0[3], const float p1[3],
                               const float p2[3], float tmin, float tmax, float *t, float *b1,
                               float *b2) {
  const float a[3] = {p0[0] - r->org[0], p0[1] - r->org[1], p0[2] - r->org[2]};
  const float b[3] = {p1[0] - r->org[0], p1[1] - r->org[1], p1[2] - r->org[2]};
  const float c[3] = {p2[0] - r->org[0], p2[1] - r->org[1], p2[2] - r->org[2]};
  return rt_intersect_rel(r, a, b, c, tmin, tmax, t, b1, b2);
}

#endif
