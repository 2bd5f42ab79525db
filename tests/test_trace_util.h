/* Geometry images with known exact surfaces and fields built without libgf's
 * field code, for the pack and trace tests: an independent reference. */
#ifndef GF_TEST_TRACE_UTIL_H
#define GF_TEST_TRACE_UTIL_H

#include <stdint.h>

#include "gf/field.h"
#include "gf/gimage.h"
#include "gf/trace.h"

/* The unit sphere at the origin through the octahedral map of the square
 * (Praun and Hoppe 2003): uv -> (2u-1, 2v-1) -> octahedron -> normalized.
 * Normals = positions. */
gf_gimage *tu_sphere_gimage(uint32_t N);

/* The torus around z, radii R and r: uv -> angles (2 pi u, 2 pi v); the
 * border's copies are bitwise equal. Normals analytic. */
gf_gimage *tu_torus_gimage(uint32_t N, double R, double r);

/* A field shell (n, box = the image's bounds padded by 1% of the largest
 * extent, uv allocated, every entry a miss). Free with tu_field_free(). */
/* libgf's field of g at n and its tracer. On failure both are NULL (the
 * field freed) and err says why. */
gf_status tu_tracer_build(const gf_gimage *g, uint32_t n, gf_field **f, gf_tracer **tr,
                          gf_error *err);

gf_field *tu_field_alloc(const gf_gimage *g, uint32_t n);
void tu_field_free(gf_field *f);

/* The object-space position of sample i of f (formats/field.md), in double. */
void tu_sample(const gf_field *f, uint32_t i, double p[3]);

/* Fills f by brute force: every segment between samples on different faces
 * against every triangle of g's mesh (double-precision Moller-Trumbore), the
 * first hit counted from sample i, as uv. Small inputs only. */
void tu_field_brute(gf_field *f, const gf_gimage *g);

/* Exact first hit t > tmin of o + t d with the mesh of g by brute force, as
 * above: 1 and *t, uv on a hit. */
int tu_mesh_hit(const gf_gimage *g, const double o[3], const double d[3], double tmin, double *t,
                double uv[2]);

/* The first hit t > tmin of o + t d with the mesh of g (gimage.h's split and
 * triangle order) by the watertight test of Woop, Benthin and Wald (JCGT
 * 2013) in double on every triangle, ties to the lower triangle index: what
 * refine must return (gf/trace.h), independently of its walk and hierarchy.
 * 1 and *t, *triangle on a hit. */
int tu_mesh_hit_exact(const gf_gimage *g, const double o[3], const double d[3], double tmin,
                      double *t, uint32_t *triangle);

/* Analytic first hits with t > tmin (1 on a hit). */
int tu_sphere_hit(const double o[3], const double d[3], double tmin, double *t);
int tu_torus_hit(double R, double r, const double o[3], const double d[3], double tmin, double tmax,
                 double *t);

/* The uv of a point on the analytic sphere / torus (the maps above, inverted). */
void tu_sphere_uv(const double p[3], double uv[2]);
void tu_torus_uv(double R, const double p[3], double uv[2]);

/* Fills f with the analytic first hits of the sphere (torus), as uv. */
void tu_field_sphere(gf_field *f);
void tu_field_torus(gf_field *f, double R, double r);

/* A reproducible uniform double in [0,1). */
double tu_rand(uint64_t *state);

#endif
