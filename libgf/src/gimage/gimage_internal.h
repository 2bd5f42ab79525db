/* Internal helpers shared by the gimage_*.c files: position welding, the
 * closest-point BVH and the seam analysis. Not part of the public API. */
#ifndef GF_GIMAGE_INTERNAL_H
#define GF_GIMAGE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "common/border.h"
#include "gf/gimage.h"
#include "gf/param.h"

/* ---- The border ------------------------------------------------------------- */

/* Border pixel k in [0, 4 (N-1)) counter-clockwise from (0, 0): the bottom
 * row, the right column, the top row backwards, the left column upwards (the
 * order of gf_gimage_border_mates()). */
static inline void gimage_border_pixel(uint32_t N, uint32_t k, uint32_t *x, uint32_t *y) {
  gf_border_pixel(N, k, x, y); /* common/border.h: the tracer walks the same cycle */
}

/* ---- Welding -------------------------------------------------------------- */

/* ids[i] = the lowest index j with bytes [j*stride, j*stride+elem) equal to
 * those of i (bitwise). elem <= 32. Returns GF_OK or GF_ERR_NOMEM (no
 * message: the caller says what was being welded). */
gf_status gimage_weld(const void *data, size_t count, size_t stride, size_t elem, uint32_t *ids);

/* ---- Closest-point BVH over triangles ------------------------------------- */

typedef struct gimage_bvh_node {
  float lo[3], hi[3]; /* rounded outwards: a conservative box */
  uint32_t index;     /* leaf: first entry of order[]; inner: the right child */
  uint32_t count;     /* leaf: triangle count; inner: 0 (the left child is next) */
} gimage_bvh_node;

typedef struct gimage_bvh {
  const double *positions; /* 3 per vertex, not owned */
  const uint32_t *faces;   /* 3 per triangle, not owned */
  uint32_t *order;         /* triangles in leaf order */
  gimage_bvh_node *nodes;
  size_t node_count;
  size_t tri_count;
} gimage_bvh;

typedef struct gimage_hit {
  double d2;       /* squared distance */
  double point[3]; /* the closest point */
  double bary[3];  /* its barycentrics in the triangle */
  uint32_t tri;    /* UINT32_MAX when nothing was closer than the bound */
} gimage_hit;

/* Builds a median-split BVH (leaves of at most 4 triangles) over the given
 * triangles; positions and faces must outlive it. Returns GF_OK or
 * GF_ERR_NOMEM (no message: the caller names the tree). */
gf_status gimage_bvh_build(gimage_bvh *bvh, const double *positions, const uint32_t *faces,
                           size_t tri_count);
void gimage_bvh_free(gimage_bvh *bvh);

/* The same for the mesh of an n x n geometry image (positions: the n*n
 * pixels; faces: its 2 (n-1)^2 triangles in gf/gimage.h's order), built
 * along the pixel grid in linear time. */
gf_status gimage_bvh_build_grid(gimage_bvh *bvh, const double *positions, const uint32_t *faces,
                                size_t n);

/* The closest point of the triangles to p, if nearer than sqrt(max_d2)
 * (pass INFINITY for no bound). hit->tri on entry is a seed: a triangle
 * (the previous answer, say) tried first, or UINT32_MAX for none. The
 * distance found does not depend on the seed; which of several equally
 * near triangles is returned may. */
void gimage_bvh_closest(const gimage_bvh *bvh, const double p[3], double max_d2, gimage_hit *hit);

/* The closest point of triangle (a, b, c) to p, with barycentrics. */
double gimage_closest_on_triangle(const double p[3], const double a[3], const double b[3],
                                  const double c[3], double out[3], double bary[3]);

/* ---- Seams ---------------------------------------------------------------- */

typedef struct gimage_seam {
  size_t boundary_edges, open_edges;
  uint32_t seam_step;      /* L, or 0 (no seam, or an end on no 1/L grid) */
  gf_param_border *border; /* the seam layout (gf/param.h's reader), or NULL when the
                              mesh does not follow it: then there is no seam to copy */
  double *max_edge;        /* per seam of border: its longest 3D border edge */
} gimage_seam;

/* Reads the uv mesh's border and seams through gf_param_border_read() (with
 * a tolerance for uv that went through decimal text) and measures each
 * seam's longest edge. A mesh whose border does not follow formats/mesh-uv.md
 * gets border = NULL and its boundary edges counted as open. The mesh must
 * have uv and valid indices. Returns GF_OK or GF_ERR_NOMEM. */
gf_status gimage_seam_analyze(const gf_mesh *mesh, gimage_seam *seam, gf_error *err);
void gimage_seam_free(gimage_seam *seam);

/* Makes mated border pixels of image bitwise equal; fills the seam fields of
 * report (which must not be NULL). */
gf_status gimage_seam_apply(const gimage_seam *seam, gf_gimage *image, gf_gimage_report *report,
                            gf_error *err);

#endif
