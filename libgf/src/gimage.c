/* The gf_gimage container (gf/gimage.h): allocation and bounds. */
#include <float.h>
#include <stdlib.h>
#include <string.h>

#include "gf/gimage.h"

gf_status gf_gimage_create(uint32_t size, unsigned attributes, gf_gimage **out, gf_error *err) {
  *out = NULL;
  if (size < GF_GIMAGE_MIN_SIZE || size > GF_GIMAGE_MAX_SIZE)
    return gf_error_set(err, GF_ERR_LIMIT, "geometry image size %u is out of range [%d, %d]",
                        size, GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE);
  gf_gimage *g = calloc(1, sizeof *g);
  if (!g) return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  size_t n = (size_t)size * size * 3;
  g->size = size;
  g->positions = calloc(n, sizeof(float));
  if (attributes & GF_MESH_NORMAL) g->normals = calloc(n, sizeof(float));
  if (attributes & GF_MESH_COLOR) g->colors = calloc(n, sizeof(float));
  if (!g->positions || ((attributes & GF_MESH_NORMAL) && !g->normals) ||
      ((attributes & GF_MESH_COLOR) && !g->colors)) {
    gf_gimage_free(g);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %ux%u geometry image", size,
                        size);
  }
  *out = g;
  return GF_OK;
}

void gf_gimage_free(gf_gimage *g) {
  if (!g) return;
  free(g->positions);
  free(g->normals);
  free(g->colors);
  free(g);
}

void gf_gimage_update_bounds(gf_gimage *g) {
  size_t n = (size_t)g->size * g->size;
  for (int k = 0; k < 3; k++) {
    g->bbox_min[k] = DBL_MAX;
    g->bbox_max[k] = -DBL_MAX;
  }
  for (size_t i = 0; i < n; i++)
    for (int k = 0; k < 3; k++) {
      double v = g->positions[3 * i + k];
      if (v < g->bbox_min[k]) g->bbox_min[k] = v;
      if (v > g->bbox_max[k]) g->bbox_max[k] = v;
    }
}
