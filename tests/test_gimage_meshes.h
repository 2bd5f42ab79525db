/* Parameterized synthetic meshes for the geometry-image tests and the bench:
 * uv in [0,1]^2 laid out as gf-param's seam contract says (formats/mesh-uv.md),
 * with seam vertices duplicated at bitwise-equal positions. Each returns NULL
 * only when out of memory; free with gf_mesh_free(). */
#ifndef GF_TEST_GIMAGE_MESHES_H
#define GF_TEST_GIMAGE_MESHES_H

#include "gf/mesh.h"

/* Torus (major radius 1, minor 0.35) on an m x m grid of uv quads. shift 0:
 * the square's opposite sides are glued (bottom to top, left to right), the
 * cut is two loops meeting at the four corners, seam step L = 1. shift 1 (m
 * even): the border slid by half a side, so the cut's node lies at the
 * middle of each side (L = 2). */
gf_mesh *gimage_synth_torus(int m, int shift);

/* Unit sphere by the octahedral map on an m x m grid (m even): each side of
 * the square is folded at its middle (uv (u,0) ~ (1-u,0), and so on), the
 * four corners are the south pole. The cut is a star of four meridian arcs
 * from the pole to the equator: nodes at the corners, leaves at the middles
 * of the sides, seam step L = 2. */
gf_mesh *gimage_synth_sphere(int m);

/* A disk: the height field z = 0.15 sin(pi u) sin(2 pi v) over the unit
 * square, uv = (x, y), on an m x m grid. No seam. */
gf_mesh *gimage_synth_disk(int m);

#endif
