/* The border of an N x N geometry image as one cycle of 4 (N - 1) pixels,
 * counter-clockwise from (0, 0): the bottom row, the right column, the top
 * row backwards, the left column upwards. The order of
 * gf_gimage_border_mates() (gf/gimage.h), so the gimage stage that links the
 * seams and the tracer that walks across them agree on it. */
#ifndef GF_COMMON_BORDER_H
#define GF_COMMON_BORDER_H

#include <assert.h>
#include <stdint.h>

/* Border pixel k in [0, 4 (N - 1)). */
static inline void gf_border_pixel(uint32_t N, uint32_t k, uint32_t *x, uint32_t *y) {
  assert(N >= 2 && k < 4 * (N - 1));
  uint32_t m = N - 1, side = k / m, s = k % m;
  switch (side) {
  case 0: *x = s, *y = 0; break;
  case 1: *x = m, *y = s; break;
  case 2: *x = m - s, *y = m; break;
  default: *x = 0, *y = m - s; break;
  }
}

/* The inverse: the index k of border pixel (x, y). */
static inline uint32_t gf_border_index(uint32_t N, uint32_t x, uint32_t y) {
  assert(N >= 2 && x < N && y < N && (x == 0 || y == 0 || x == N - 1 || y == N - 1));
  uint32_t m = N - 1;
  if (y == 0 && x < m)
    return x;
  if (x == m && y < m)
    return m + y;
  if (y == m && x > 0)
    return 2 * m + (m - x);
  return 3 * m + (m - y);
}

#endif
