/* gf/gimage.h - geometry images (Gu, Gortler and Hoppe 2002).
 *
 * A geometry image is an N x N grid of surface points resampled from a mesh
 * parameterized onto the unit square (gf-param's output). Pixel (x, y), x to
 * the right and y down the data window, holds the surface point at
 * uv = (x / (N-1), y / (N-1)); the square's border is sampled exactly.
 *
 * Its triangle mesh (what gf-field intersects and gf-view rasterizes): each
 * pixel quad with corners p00 = (x, y), p10 = (x+1, y), p11 = (x+1, y+1) and
 * p01 = (x, y+1) is split along the p00-p11 diagonal into the triangles
 * (p00, p10, p11) and (p00, p11, p01). Quad (x, y), 0 <= x, y < N-1, gives
 * triangles 2 * (y * (N-1) + x) and 2 * (y * (N-1) + x) + 1, in that order.
 * Within triangle (a, b, c) with barycentrics (1-s-t, s, t) the surface uv is
 * the same combination of the three pixels' uv.
 *
 * File format: formats/gimage.md.
 */
#ifndef GF_GIMAGE_H
#define GF_GIMAGE_H

#include <stdint.h>
#include "gf/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

#define GF_GIMAGE_MIN_SIZE 2
#define GF_GIMAGE_MAX_SIZE 8192

typedef struct gf_gimage {
  uint32_t size;      /* N */
  float *positions;   /* 3 * N * N floats, pixel (x, y) at index 3 * (y * N + x) */
  float *normals;     /* 3 * N * N unit normals, or NULL */
  float *colors;      /* 3 * N * N linear RGB, or NULL */
  double bbox_min[3]; /* bounding box of the positions */
  double bbox_max[3];
  uint64_t source_hash; /* FNV-1a 64 of the source mesh's positions and faces; 0 if unknown */
} gf_gimage;

/* Allocates an N x N image; attributes is a mask of GF_MESH_NORMAL and
 * GF_MESH_COLOR (positions are always present). Free with gf_gimage_free(). */
GF_API gf_status gf_gimage_create(uint32_t size, unsigned attributes, gf_gimage **out,
                                  gf_error *err);

GF_API void gf_gimage_free(gf_gimage *image);

/* Recomputes bbox_min/bbox_max from the positions. */
GF_API void gf_gimage_update_bounds(gf_gimage *image);

/* Reads a geometry image EXR (formats/gimage.md). Safe on untrusted input.
 * Free with gf_gimage_free(). */
GF_API gf_status gf_gimage_read(const char *path, gf_gimage **out, gf_error *err);

#ifdef __cplusplus
}
#endif
#endif
