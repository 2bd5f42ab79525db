/* Small helpers every stage shares: union-find, the FNV-1a hash, boxes and
 * triangle areas. Header-only (static inline) because they sit in inner
 * loops. */
#ifndef GF_COMMON_UTIL_H
#define GF_COMMON_UTIL_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

/* ---- union-find over 0..n-1 (parent[i] = i initially) ------------------ */

/* The root of x's class, halving the path on the way. */
static inline uint32_t gf_uf_find(uint32_t *parent, uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

/* Joins the classes of a and b; the lower root becomes the root of both, so
 * every class is named by its lowest member (a rule the formats rely on). */
static inline uint32_t gf_uf_union_low(uint32_t *parent, uint32_t a, uint32_t b) {
  a = gf_uf_find(parent, a);
  b = gf_uf_find(parent, b);
  if (a < b)
    parent[b] = a;
  else if (b < a)
    parent[a] = b;
  return a < b ? a : b;
}

/* ---- FNV-1a, 64 bits, fed little-endian byte by byte (host-independent) - */

#define GF_FNV64_BASIS 0xcbf29ce484222325ull
#define GF_FNV64_PRIME 0x100000001b3ull

/* Feeds the n low bytes of v, lowest first. */
static inline uint64_t gf_fnv64(uint64_t h, uint64_t v, int n) {
  for (int i = 0; i < n; i++) {
    h ^= (v >> (8 * i)) & 0xff;
    h *= GF_FNV64_PRIME;
  }
  return h;
}

/* ---- boxes (float, as the images and fields store them) ---------------- */

static inline void gf_box_empty(float lo[3], float hi[3]) {
  for (int k = 0; k < 3; k++) {
    lo[k] = INFINITY;
    hi[k] = -INFINITY;
  }
}

static inline void gf_box_grow(float lo[3], float hi[3], const float blo[3], const float bhi[3]) {
  for (int k = 0; k < 3; k++) {
    if (blo[k] < lo[k])
      lo[k] = blo[k];
    if (bhi[k] > hi[k])
      hi[k] = bhi[k];
  }
}

static inline void gf_box_grow_point(float lo[3], float hi[3], const float p[3]) {
  gf_box_grow(lo, hi, p, p);
}

/* Half the surface area of a box (the SAH's cost); 0 for an empty box. */
static inline float gf_box_half_area(const float lo[3], const float hi[3]) {
  float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
  return dx < 0 || dy < 0 || dz < 0 ? 0.0f : dx * dy + dy * dz + dz * dx;
}

/* ---- triangles (binary64) ---------------------------------------------- */

/* (b - a) x (c - a): twice the area times the unit normal. */
static inline void gf_tri_cross(const double a[3], const double b[3], const double c[3],
                                double n[3]) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  n[0] = u[1] * v[2] - u[2] * v[1];
  n[1] = u[2] * v[0] - u[0] * v[2];
  n[2] = u[0] * v[1] - u[1] * v[0];
}

/* The area of triangle abc. */
static inline double gf_tri_area(const double a[3], const double b[3], const double c[3]) {
  double n[3];
  gf_tri_cross(a, b, c, n);
  return 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

#endif
