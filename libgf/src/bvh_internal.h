/* The BVH's layout and its packet query, shared by bvh.c and field_build.c.
 * Private to libgf. */
#ifndef GF_BVH_INTERNAL_H
#define GF_BVH_INTERNAL_H

#include <stdint.h>

#include "gf/bvh.h"

/* 4-lane float and int vectors (GCC/Clang vector extensions: SSE on x86-64,
 * NEON on arm64, plain code elsewhere). Lane arithmetic is IEEE single
 * precision, operation for operation the same as the scalar test. */
typedef float bvh_v4f __attribute__((vector_size(16)));
typedef int32_t bvh_v4i __attribute__((vector_size(16)));

/* A fan: up to BVH_FAN_LANES rays that share one origin and one kz axis of
 * the watertight test (so the shear's axis permutation is common to all). */
#define BVH_FAN_GROUPS 2
#define BVH_FAN_LANES (4 * BVH_FAN_GROUPS)

typedef struct bvh_node {
  float lo[3], hi[3]; /* padded bounds */
  uint32_t index;     /* interior: the right child (the left child is this node + 1);
                         leaf: the first triangle */
  uint16_t count;     /* 0: interior; leaf: number of triangles */
  uint16_t axis;      /* interior: the split axis, for the visiting order */
} bvh_node;

struct gf_bvh {
  bvh_node *nodes;
  size_t node_count;
  float *tris;   /* 9 floats per stored triangle (p0 p1 p2), in leaf order */
  uint32_t *ids; /* the caller's triangle index of each stored triangle */
  size_t tri_count;
  float lo[3], hi[3]; /* unpadded bounds of the stored triangles */
  double pad;
  int depth; /* the deepest leaf (root = 0) */
};

typedef struct bvh_fan {
  /* Filled by the caller: */
  float org[3];
  int kx, ky, kz;
  int count;                           /* lanes in use, 1..BVH_FAN_LANES */
  bvh_v4f sx[BVH_FAN_GROUPS];          /* rt_ray_setup's constants, per lane */
  bvh_v4f sy[BVH_FAN_GROUPS];
  bvh_v4f sz[BVH_FAN_GROUPS];
  bvh_v4f inv[3][BVH_FAN_GROUPS];      /* bvh_box_inverse() of each direction component */
  bvh_v4f tmax[BVH_FAN_GROUPS];        /* hits need 0 < t <= tmax; unused lanes: -1 */
  /* Results: the first hit per lane, or prim == INT32_MAX for a miss. */
  bvh_v4f t[BVH_FAN_GROUPS];
  bvh_v4f b1[BVH_FAN_GROUPS];
  bvh_v4f b2[BVH_FAN_GROUPS];
  bvh_v4i prim[BVH_FAN_GROUPS];
} bvh_fan;

/* The reciprocal the box test uses: zero components are replaced by a tiny
 * number of the same sign, which keeps every slab product finite and the
 * test conservative. */
float bvh_box_inverse(float d);

/* Traces every lane of the fan to its first hit (smallest t, ties to the
 * lowest triangle index): exactly what rt_intersect over every triangle
 * gives for that lane. */
void bvh_fan_first_hit(const gf_bvh *bvh, bvh_fan *fan);

/* The same for `count` fans that share one origin and kz, traversed together
 * (a stream of packets: each node is fetched once for all fans that reach
 * it, and the packets' box tests are independent of each other). `scratch`
 * holds bvh_stream_scratch_size(bvh, count) uint16_t. */
size_t bvh_stream_scratch_size(const gf_bvh *bvh, int count);
void bvh_stream_first_hit(const gf_bvh *bvh, bvh_fan *fans, int count, uint16_t *scratch);

/* ---- A BVH over a geometry image's blocks --------------------------------
 * The field build's tree: leaves are blocks of BVH_GRID_B x BVH_GRID_B pixel
 * quads read straight from the image (no triangle copies: the whole tree and
 * the image stay in the caches), and the leaf test computes each edge
 * function once for the two triangles that share the edge. An edge function
 * with its endpoints swapped is the exact negation, so every triangle gets
 * the very bits rt_intersect would compute for it. */
#define BVH_GRID_B 4

typedef struct bvh_grid {
  bvh_node *nodes;
  size_t node_count;
  int depth;
  const float *positions; /* the image's, not owned: 3 floats per pixel */
  uint32_t size;          /* N */
  uint32_t blocks_x, blocks_y;
  uint32_t *blocks;    /* block (by * blocks_x + bx) of each leaf, in leaf order */
  uint32_t *tri_valid; /* per block: bit 2 (r B + c) + k for a triangle with 3 distinct corners */
  uint64_t *edge_live; /* per block: bit per edge whose two endpoints differ */
  size_t triangles;    /* valid triangles */
  float lo[3], hi[3];
  double pad;
} bvh_grid;

/* Builds the tree over the N x N image `positions` (which must outlive it);
 * threads as in gf_bvh_options. Fails on non-finite positions. */
gf_status bvh_grid_build(const float *positions, uint32_t size, int threads, bvh_grid **out,
                         gf_error *err);
void bvh_grid_free(bvh_grid *grid);
size_t bvh_grid_memory(const bvh_grid *grid);

/* bvh_stream_first_hit over a grid; triangle ids as in gf/gimage.h. */
size_t bvh_grid_scratch_size(const bvh_grid *grid, int count);
void bvh_grid_stream_first_hit(const bvh_grid *grid, bvh_fan *fans, int count,
                               uint16_t *scratch);
int bvh_grid_reaches(const bvh_grid *grid, const float org[3], const float inv[3], float tmax);

/* Conservative test of one ray against the root box: 0 means no triangle can
 * be hit with 0 < t <= tmax. */
int bvh_ray_reaches(const gf_bvh *bvh, const float org[3], const float inv[3], float tmax);

#endif
