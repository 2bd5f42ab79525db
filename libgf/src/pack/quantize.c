/* The 16-bit encodings of .gfp sections (formats/gfp.md, "Encodings"). Each
 * decoder is written the way a shader samples the texture: a unorm16 texel
 * reads as q / 65535 in single precision, then the formula of the spec. */
#include <math.h>

#include "pack_internal.h"

uint16_t gfq_unorm16(double x) {
  if (!(x > 0))
    return 0; /* also NaN */
  if (x >= 1)
    return 65535;
  return (uint16_t)lrint(x * 65535.0);
}

void gfq_uv_encode(float u, float v, uint16_t q[2]) {
  if (!(u >= 0) || !(v >= 0)) {
    q[0] = q[1] = GFP_UV16_MISS;
    return;
  }
  double a = u > 1 ? 1 : u, b = v > 1 ? 1 : v;
  q[0] = (uint16_t)lrint(a * GFP_UV16_SCALE);
  q[1] = (uint16_t)lrint(b * GFP_UV16_SCALE);
}

int gf_pack_uv16_decode(const uint16_t q[2], float *u, float *v) {
  if (q[0] == GFP_UV16_MISS || q[1] == GFP_UV16_MISS)
    return 0;
  *u = (float)(q[0] / GFP_UV16_SCALE);
  *v = (float)(q[1] / GFP_UV16_SCALE);
  return 1;
}

void gfq_position_encode(const float p[3], const double lo[3], const double hi[3], uint16_t q[3]) {
  for (int k = 0; k < 3; k++)
    q[k] = gfq_unorm16((p[k] - lo[k]) / (hi[k] - lo[k]));
}

void gfq_position_decode(const uint16_t q[3], const double lo[3], const double hi[3], float p[3]) {
  for (int k = 0; k < 3; k++)
    p[k] = (float)(lo[k] + (hi[k] - lo[k]) * (q[k] / 65535.0));
}

static double sign_not_zero(double x) {
  return x < 0 ? -1.0 : 1.0;
}

/* The octahedral map of a unit vector to [-1,1]^2. */
static void oct_project(const float n[3], double e[2]) {
  double x = n[0], y = n[1], z = n[2];
  double s = fabs(x) + fabs(y) + fabs(z);
  if (!(s > 0)) {
    e[0] = 0;
    e[1] = 0;
    return;
  }
  x /= s;
  y /= s;
  if (z < 0) {
    double ox = (1 - fabs(y)) * sign_not_zero(x);
    double oy = (1 - fabs(x)) * sign_not_zero(y);
    x = ox;
    y = oy;
  }
  e[0] = x;
  e[1] = y;
}

void gfq_oct_decode(const uint16_t q[2], float n[3]) {
  float ex = (float)q[0] / 65535.0f * 2.0f - 1.0f;
  float ey = (float)q[1] / 65535.0f * 2.0f - 1.0f;
  float z = 1.0f - fabsf(ex) - fabsf(ey);
  float x = ex, y = ey;
  if (z < 0) {
    x = (1.0f - fabsf(ey)) * (ex < 0 ? -1.0f : 1.0f);
    y = (1.0f - fabsf(ex)) * (ey < 0 ? -1.0f : 1.0f);
  }
  float len = sqrtf(x * x + y * y + z * z);
  n[0] = x / len;
  n[1] = y / len;
  n[2] = z / len;
}

void gfq_oct_encode(const float n[3], uint16_t q[2]) {
  double e[2];
  oct_project(n, e);
  double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
  double fx = floor((e[0] * 0.5 + 0.5) * 65535.0), fy = floor((e[1] * 0.5 + 0.5) * 65535.0);
  /* Closest by distance between unit vectors: a cosine near 1 would drown
   * the candidates' differences (1e-10) in the binary32 decode's (6e-8). */
  double best = INFINITY;
  for (int dy = 0; dy <= 1; dy++)
    for (int dx = 0; dx <= 1; dx++) {
      double cx = fx + dx, cy = fy + dy;
      if (cx < 0 || cx > 65535 || cy < 0 || cy > 65535)
        continue;
      uint16_t c[2] = {(uint16_t)cx, (uint16_t)cy};
      float d[3];
      gfq_oct_decode(c, d);
      double dist = 0;
      for (int k = 0; k < 3; k++) {
        double t = d[k] - (len > 0 ? n[k] / len : 0);
        dist += t * t;
      }
      if (dist < best) {
        best = dist;
        q[0] = c[0];
        q[1] = c[1];
      }
    }
  if (best == INFINITY)
    q[0] = q[1] = 32768; /* unreachable for finite input */
}
