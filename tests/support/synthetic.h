/* Synthetic meshes made in code for the tests and benchmarks: every topology
 * class gf handles, at any resolution, with known exact geometry. Each returns
 * NULL only when out of memory; free with gf_mesh_free(). */
#ifndef GF_TEST_SYNTHETIC_H
#define GF_TEST_SYNTHETIC_H

#include "gf/mesh.h"

/* The unit square [0,1]^2 at z = 0, nx by ny quads, each split in two: a disk. */
gf_mesh *gf_synth_grid(int nx, int ny);

/* Unit sphere: an icosahedron subdivided `level` times, projected (genus 0,
 * 20 * 4^level faces). */
gf_mesh *gf_synth_sphere(int level);

/* Upper unit hemisphere (z >= 0), `rings` rings of `segments` quads from the
 * pole to the equator: a disk whose boundary is the equator. */
gf_mesh *gf_synth_hemisphere(int rings, int segments);

/* Torus around z: major radius R, minor radius r, nu x nv quads (genus 1). */
gf_mesh *gf_synth_torus(double R, double r, int nu, int nv);

/* The boundary of a slab of w x 3 x 1 voxels with `holes` square holes through
 * it (w = 2 * holes + 1), each voxel face split into s x s quads: a closed
 * surface of genus `holes` with sharp edges. holes = 0 gives a 1 x 3 x 1 box. */
gf_mesh *gf_synth_holed_slab(int holes, int s);

/* A closed genus-4 surface in place of a scanned one (such as fertility):
 * gf_synth_holed_slab(4, s) (a 9 x 3 x 1 slab with four holes, 172 s^2
 * triangles), its creases rounded by `smooth` rounds of Taubin smoothing
 * (0: none). Euler characteristic -6, one component, no boundary. */
gf_mesh *gf_synth_genus4(int s, int smooth);

/* The cube [-1,1]^3, each face s x s quads: genus 0 with sharp corners. */
gf_mesh *gf_synth_cube(int s);

/* Open cylinder of radius 1 around z, height 2: two boundary loops. */
gf_mesh *gf_synth_cylinder(int segments, int rows);

#endif
