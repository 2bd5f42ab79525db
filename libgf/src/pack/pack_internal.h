/* Private to libgf: the .gfp layout constants (formats/gfp.md) and the
 * quantizers (quantize.c) shared by the writer, the reader and the tracer. */
#ifndef GF_PACK_INTERNAL_H
#define GF_PACK_INTERNAL_H

#include <stdint.h>
#include <string.h>

#include "gf/pack.h"

/* Sections start at multiples of this many bytes (zero padding between). */
#define GFP_ALIGN 64
/* A field and a geometry image go together only in one local frame: the
 * field's box and samples are relative to the image's origin. */
static inline gf_status gfp_same_frame(const gf_field *f, const gf_gimage *g, gf_error *err) {
  if (memcmp(f->origin, g->origin, sizeof f->origin) == 0)
    return GF_OK;
  return gf_error_set(err, GF_ERR_INVALID,
                      "the field's origin (%.17g, %.17g, %.17g) is not the geometry image's "
                      "(%.17g, %.17g, %.17g): they are in different frames",
                      f->origin[0], f->origin[1], f->origin[2], g->origin[0], g->origin[1],
                      g->origin[2]);
}

/* The reserved 16-bit field code: a miss. */
#define GFP_UV16_MISS 65535u
/* A hit's uv code q means q / GFP_UV16_SCALE. */
#define GFP_UV16_SCALE 65534.0
/* zstd cannot expand data by more than this ratio (an RLE block: 4 bytes for
 * 128 KiB), so a declared raw size above stored * ratio is a lie. */
#define GFP_MAX_RATIO 32768u

/* ---- Little-endian access ------------------------------------------------ */

static inline void gfp_put16(unsigned char *p, uint32_t v) {
  p[0] = (unsigned char)v;
  p[1] = (unsigned char)(v >> 8);
}
static inline void gfp_put32(unsigned char *p, uint32_t v) {
  for (int k = 0; k < 4; k++)
    p[k] = (unsigned char)(v >> (8 * k));
}
static inline void gfp_put64(unsigned char *p, uint64_t v) {
  for (int k = 0; k < 8; k++)
    p[k] = (unsigned char)(v >> (8 * k));
}
static inline void gfp_putf64(unsigned char *p, double v) {
  uint64_t u;
  memcpy(&u, &v, 8);
  gfp_put64(p, u);
}
static inline uint32_t gfp_get16(const unsigned char *p) {
  return p[0] | (uint32_t)p[1] << 8;
}
static inline uint32_t gfp_get32(const unsigned char *p) {
  return p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t gfp_get64(const unsigned char *p) {
  return gfp_get32(p) | (uint64_t)gfp_get32(p + 4) << 32;
}
static inline double gfp_getf64(const unsigned char *p) {
  uint64_t u = gfp_get64(p);
  double v;
  memcpy(&v, &u, 8);
  return v;
}

/* ---- Quantizers (quantize.c) ---------------------------------------------- */

/* x in [0,1] (clamped) to round(x * 65535). */
uint16_t gfq_unorm16(double x);

/* A field entry: (u, v) in [0,1]^2 to round(u * 65534), round(v * 65534); a
 * miss (u < 0 or v < 0) to (65535, 65535). */
void gfq_uv_encode(float u, float v, uint16_t q[2]);
/* Returns 0 for a miss (either code 65535), else 1 and the uv. */
int gfq_uv_decode(const uint16_t q[2], float *u, float *v);

/* A position relative to the box: (p - lo) / (hi - lo) per axis, 16 bits. */
void gfq_position_encode(const float p[3], const double lo[3], const double hi[3], uint16_t q[3]);
void gfq_position_decode(const uint16_t q[3], const double lo[3], const double hi[3], float p[3]);

/* Octahedral unit vectors (Cigolle et al., "A Survey of Efficient
 * Representations for Independent Unit Vectors", JCGT 3(2), 2014), 16 bits
 * per coordinate; the encoder picks, among the 4 codes around the rounded
 * one, the code whose decoded vector is closest to the input. */
void gfq_oct_encode(const float n[3], uint16_t q[2]);
void gfq_oct_decode(const uint16_t q[2], float n[3]);

/* ---- The geometry image as a surface ------------------------------------ */

/* A 3-channel attribute of an N x N image at uv, interpolated linearly on the
 * image's triangles (gf/gimage.h: quad (x, y) split along p00-p11), which is
 * exactly the surface gf-field intersects and gf-view rasterizes. */
static inline void gfp_gimage_eval(const float *a, uint32_t N, double u, double v, double out[3]) {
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
  double fx = fx0 - x, fy = fy0 - y;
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
