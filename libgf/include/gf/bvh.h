/* gf/bvh.h - exact ray casting on triangle meshes: a bounding volume hierarchy
 * (binned SAH) and the watertight ray-triangle test.
 *
 * For exact ray casting on any triangle mesh: the benchmarks' ground truth
 * on the original mesh and gf-view's CPU reference renderer. (gf-field uses
 * the same test and the same build through a tree specialised to geometry
 * images, whose leaves are blocks of pixel quads; its results equal this
 * one's bit for bit.) Speed, one thread: about 1 M incoherent rays per second
 * on a 60K-triangle mesh.
 *
 * Exactness. The ray-triangle test is the watertight test of Woop, Benthin and
 * Wald, "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013, in single
 * precision with the paper's double-precision fallback for edge functions that
 * come out exactly zero: a ray through a shared edge or vertex of a closed
 * mesh always hits at least one of the triangles around it. The traversal is
 * conservative with respect to that test: every node box is padded (by
 * GF_BVH_PAD_FRACTION of the scene's largest extent) beyond what the rounding
 * of the box test and of the triangle test can move a hit, so a query returns
 * exactly what testing every triangle would return, for ray origins within
 * 50 scene extents of the scene (farther origins still get hits that are
 * hits of the test, but a grazing one may be missed). Among several triangles
 * hit at the same t, the one with the lowest index wins, so results never
 * depend on the tree's shape or the traversal order.
 *
 * Thread safety: a built gf_bvh is immutable; any number of threads may query
 * it concurrently.
 */
#ifndef GF_BVH_H
#define GF_BVH_H

#include <stddef.h>
#include <stdint.h>

#include "gf/mesh.h"
#include "gf/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Node boxes are padded by this fraction of the scene's largest extent. */
#define GF_BVH_PAD_FRACTION (1.0 / 4096.0)

/* The most triangles a BVH holds (2^28, as gf meshes). */
#define GF_BVH_MAX_TRIANGLES ((size_t)1 << 28)

/* gf_hit.triangle of a miss. */
#define GF_BVH_MISS UINT32_MAX

typedef struct gf_bvh gf_bvh;

typedef struct gf_bvh_options {
  unsigned max_leaf_size; /* 0: 8; leaves are chosen by SAH up to this many triangles */
  int threads;            /* 0: all cores (the build splits the top of the tree); 1: one */
} gf_bvh_options;

/* A ray o + t d. d need not be normalized; t is measured in units of |d|. */
typedef struct gf_ray {
  float org[3];
  float dir[3];
  float tmin; /* hits need t > tmin */
  float tmax; /* and t <= tmax */
} gf_ray;

/* A first hit. The hit point is (1 - u - v) * p0 + u * p1 + v * p2 over the
 * triangle's corners p0, p1, p2 in the order the triangle lists them. */
typedef struct gf_hit {
  uint32_t triangle; /* index into the triangle list the BVH was built from; GF_BVH_MISS */
  float t;
  float u, v;
} gf_hit;

/* Builds a BVH over `triangle_count` triangles that index `vertex_count`
 * float positions (3 floats each, x y z). Both arrays are copied: the caller
 * may free them afterwards. Triangles that use one vertex position twice
 * (bitwise, as at a collapsed geometry-image border) can never be hit and are
 * left out. Fails with GF_ERR_INVALID on an index out of range or a
 * non-finite coordinate of a referenced vertex, GF_ERR_LIMIT above
 * GF_BVH_MAX_TRIANGLES. options may be NULL. Free with gf_bvh_free(). Memory:
 * about 100 bytes per triangle. */
GF_API gf_status gf_bvh_build(const float *positions, size_t vertex_count,
                              const uint32_t *triangles, size_t triangle_count,
                              const gf_bvh_options *options, gf_bvh **out, gf_error *err);

/* Same over a gf_mesh (positions rounded to float; triangle i is face i). */
GF_API gf_status gf_bvh_build_mesh(const gf_mesh *mesh, const gf_bvh_options *options, gf_bvh **out,
                                   gf_error *err);

GF_API void gf_bvh_free(gf_bvh *bvh);

/* Bytes the BVH occupies. */
GF_API size_t gf_bvh_memory(const gf_bvh *bvh);

/* First hit of `ray` with tmin < t <= tmax: the smallest t, ties to the lowest
 * triangle index. Returns 1 and fills *hit on a hit; returns 0 and sets
 * hit->triangle = GF_BVH_MISS otherwise. A ray with a zero or non-finite
 * direction, or a NaN origin, misses. */
GF_API int gf_bvh_intersect(const gf_bvh *bvh, const gf_ray *ray, gf_hit *hit);

/* Same, keeping the hit with the LARGEST t (ties to the lowest index): the
 * first hit counted from the other end of a segment, with the same rounding
 * as gf_bvh_intersect along that segment's direction. */
GF_API int gf_bvh_intersect_last(const gf_bvh *bvh, const gf_ray *ray, gf_hit *hit);

/* 1 when any triangle is hit with tmin < t <= tmax (shadow rays). */
GF_API int gf_bvh_occluded(const gf_bvh *bvh, const gf_ray *ray);

/* The watertight test itself against one triangle (p0, p1, p2): returns 1 and
 * sets *t, *u, *v (barycentrics of p1 and p2) when tmin < t <= tmax. The BVH
 * queries return exactly what this returns for the winning triangle. */
GF_API int gf_ray_triangle(const gf_ray *ray, const float p0[3], const float p1[3],
                           const float p2[3], float *t, float *u, float *v);

#ifdef __cplusplus
}
#endif
#endif
