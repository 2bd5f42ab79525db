/* Little-endian loads and stores of the file formats (.gfp, formats/gfp.md),
 * byte by byte, so that they hold on any host and any alignment. */
#ifndef GF_COMMON_ENDIAN_H
#define GF_COMMON_ENDIAN_H

#include <stdint.h>
#include <string.h>

static inline void gf_le_put16(unsigned char *p, uint32_t v) {
  p[0] = (unsigned char)v;
  p[1] = (unsigned char)(v >> 8);
}
static inline void gf_le_put32(unsigned char *p, uint32_t v) {
  for (int k = 0; k < 4; k++)
    p[k] = (unsigned char)(v >> (8 * k));
}
static inline void gf_le_put64(unsigned char *p, uint64_t v) {
  for (int k = 0; k < 8; k++)
    p[k] = (unsigned char)(v >> (8 * k));
}
static inline void gf_le_putf64(unsigned char *p, double v) {
  uint64_t u;
  memcpy(&u, &v, 8);
  gf_le_put64(p, u);
}
static inline uint32_t gf_le_get16(const unsigned char *p) {
  return p[0] | (uint32_t)p[1] << 8;
}
static inline uint32_t gf_le_get32(const unsigned char *p) {
  return p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}
static inline uint64_t gf_le_get64(const unsigned char *p) {
  return gf_le_get32(p) | (uint64_t)gf_le_get32(p + 4) << 32;
}
static inline double gf_le_getf64(const unsigned char *p) {
  uint64_t u = gf_le_get64(p);
  double v;
  memcpy(&v, &u, 8);
  return v;
}

#endif
