/* The seam's border mates of a geometry image (gf/gimage.h,
 * gf_gimage_border_mates): the table the tracer's walk (trace_refine.c) and
 * gf-view's shader use to cross the cut. Sorting the border pixels by their
 * position bits groups the copies of each cut point; linking each group into
 * a cycle lets a walk try every copy in turn from any one of them. */
#include <stdlib.h>
#include <string.h>

#include "gf/gimage.h"
#include "gimage_internal.h"

typedef struct border_key {
  uint32_t bits[3];
  uint32_t index;
} border_key;

static int border_key_cmp(const void *pa, const void *pb) {
  const border_key *a = pa, *b = pb;
  for (int k = 0; k < 3; k++)
    if (a->bits[k] != b->bits[k])
      return a->bits[k] < b->bits[k] ? -1 : 1;
  return a->index < b->index ? -1 : a->index > b->index;
}

gf_status gf_gimage_border_mates(uint32_t size, const float *positions, int32_t *mate,
                                 gf_error *err) {
  if (size < GF_GIMAGE_MIN_SIZE || size > GF_GIMAGE_MAX_SIZE || !positions || !mate)
    return gf_error_set(err, GF_ERR_ARGUMENT,
                        "border mates: need a %u..%u image, its positions and the table",
                        GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE);
  uint32_t N = size, M = 4 * (N - 1);
  border_key *keys = malloc(M * sizeof *keys);
  if (!keys)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for %u border pixels", M);
  for (uint32_t k = 0; k < M; k++) {
    uint32_t x, y;
    gimage_border_pixel(N, k, &x, &y);
    memcpy(keys[k].bits, positions + 3 * ((size_t)y * N + x), 12);
    for (int c = 0; c < 3; c++)
      if (keys[k].bits[c] == 0x80000000u) /* +0 and -0 are one point */
        keys[k].bits[c] = 0;
    keys[k].index = k;
  }
  qsort(keys, M, sizeof *keys, border_key_cmp);
  for (uint32_t a = 0; a < M;) {
    uint32_t b = a + 1;
    while (b < M && memcmp(keys[b].bits, keys[a].bits, 12) == 0)
      b++;
    for (uint32_t i = a; i < b; i++)
      mate[keys[i].index] = (int32_t)keys[i + 1 < b ? i + 1 : a].index;
    a = b;
  }
  free(keys);
  return GF_OK;
}
