/* Geometry images with known surfaces for the field tests, built directly
 * (no mesh, no gf-param): closed ones whose border copies are bitwise equal,
 * one with collapsed rows, and flat sheets placed on the field's sample
 * lines. */
#ifndef GF_TEST_FIELD_UTIL_H
#define GF_TEST_FIELD_UTIL_H

#include <stdint.h>

#include "gf/field.h"
#include "gf/gimage.h"

/* Sphere of radius 1 (times 1 + bump * a smooth bump pattern) through the
 * octahedral map of the square; mirrored border pixels are bitwise equal, so
 * its mesh is watertight. */
gf_gimage *fu_sphere(uint32_t N, double bump);

/* Torus around z (radii R, r), periodic in both directions. */
gf_gimage *fu_torus(uint32_t N, double R, double r);

/* Latitude-longitude sphere: row 0 and row N-1 collapse to the poles (every
 * triangle there has a repeated corner), column N-1 repeats column 0. */
gf_gimage *fu_latlong(uint32_t N);

/* A flat sheet at z = 0 whose pixel (x, y) sits at (xs[x], ys[y], 0). */
gf_gimage *fu_sheet(uint32_t N, const float *xs, const float *ys);

/* The hit point of a field entry's uv on the image's mesh (gf/gimage.h's
 * triangles), in double. */
void fu_point_at_uv(const gf_gimage *g, double u, double v, double p[3]);

#endif
