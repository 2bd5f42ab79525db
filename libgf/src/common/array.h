/* Growable arrays: the one capacity rule (doubling, with the overflow
 * checks) every stage's appended-to arrays share. Header-only (static
 * inline) because appends sit in inner loops. */
#ifndef GF_COMMON_ARRAY_H
#define GF_COMMON_ARRAY_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "gf/status.h"

/* Grows *p, an array of *cap elements of `elem` bytes, to hold at least
 * `need`. GF_ERR_NOMEM when it cannot (no message is set: the caller names
 * what it was reading; *p and *cap are unchanged). */
static inline gf_status gf_array_grow(void **p, size_t *cap, size_t need, size_t elem) {
  if (need <= *cap)
    return GF_OK;
  size_t n = *cap ? *cap : 16;
  while (n < need) {
    if (n > SIZE_MAX / 2)
      return GF_ERR_NOMEM;
    n *= 2;
  }
  if (elem == 0 || n > SIZE_MAX / elem)
    return GF_ERR_NOMEM;
  void *q = realloc(*p, n * elem);
  if (!q)
    return GF_ERR_NOMEM;
  *p = q;
  *cap = n;
  return GF_OK;
}

#endif
