/* gf-param (gf/param.h): every topology class, the output contract, the
 * seam contract, distortion bounds, and bad input. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/param.h"
#include "synthetic.h"
#include "test_support.h"

/* Conformal bounds on smooth synthetic surfaces, measured with some margin
 * (formats/mesh-uv.md states them). The hemisphere is a disk: four corners on
 * its equator cost the most. The sphere is cut along one path whose ends are
 * corners of angle 2 pi mapped to pi / 2. */
#define HEMISPHERE_QC_MEAN 1.45
#define SPHERE_QC_MEAN 2.15

static double diag_of(const gf_mesh *m) {
  double lo[3], hi[3];
  gf_mesh_bounds(m, lo, hi);
  return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
              (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* The 3D point at perimeter coordinate s on the border polyline. */
static void border_point(const gf_mesh *m, const gf_param_border *b, double s, double p[3]) {
  size_t n = b->count;
  for (size_t i = 0; i < n; i++) {
    double s0 = b->sigma[i], s1 = i + 1 < n ? b->sigma[i + 1] : 4.0;
    if (s < s0 || s > s1)
      continue;
    double t = s1 > s0 ? (s - s0) / (s1 - s0) : 0;
    const double *a = m->positions + 3 * (size_t)b->vertices[i];
    const double *c = m->positions + 3 * (size_t)b->vertices[(i + 1) % n];
    for (int k = 0; k < 3; k++)
      p[k] = a[k] + t * (c[k] - a[k]);
    return;
  }
  p[0] = p[1] = p[2] = NAN;
}

typedef struct expect {
  long genus;
  size_t loops;
  int cut; /* 1: the input must be cut */
} expect;

/* Runs gf_param_build and checks the whole output contract. Returns the report. */
static gf_param_report check_run(const char *name, const gf_mesh *in, const gf_param_options *o,
                                 expect ex, gf_mesh **keep) {
  gf_param_report r;
  memset(&r, 0, sizeof r);
  gf_error err = {0};
  gf_mesh *out = NULL;
  uint32_t *src = NULL;
  gf_status s = gf_param_build(in, o, &out, &src, &r, &err);
  CHECK_OK(s, &err);
  if (s) {
    fprintf(stderr, "  (%s)\n", name);
    return r;
  }
  CHECK_INT(r.genus, ex.genus);
  CHECK_INT(r.boundary_loops, ex.loops);
  CHECK(ex.cut ? r.cut_edges > 0 : r.cut_edges == 0);
  /* uv: on the unit square, on the 2^-24 grid, no flipped or flat triangle */
  CHECK_INT(r.quality.flipped_triangles, 0);
  CHECK_INT(r.quality.degenerate_triangles, 0);
  CHECK(r.quality.uv_in_unit_square);
  gf_param_quality q;
  CHECK_OK(gf_param_measure(out, &q, &err), &err);
  CHECK_INT(q.flipped_triangles, 0);
  CHECK_INT(q.degenerate_triangles, 0);
  size_t off_grid = 0, moved = 0, inserted = 0;
  for (size_t v = 0; v < out->vertex_count; v++) {
    for (int k = 0; k < 2; k++) {
      double x = out->uv[2 * v + k] * (double)(1 << GF_PARAM_UV_BITS);
      if (x != floor(x))
        off_grid++;
    }
    if (src[v] == UINT32_MAX) {
      inserted++;
      continue;
    }
    if (src[v] >= in->vertex_count ||
        memcmp(out->positions + 3 * v, in->positions + 3 * (size_t)src[v], 3 * sizeof(double)))
      moved++;
  }
  CHECK_INT(off_grid, 0);
  CHECK_INT(moved, 0);
  /* every split adds a midpoint (two copies when it lies on the cut) */
  CHECK(inserted >= r.split_edges && (inserted == 0) == (r.split_edges == 0));
  /* one disk */
  gf_topology *t = NULL;
  CHECK_OK(gf_mesh_topology(out, &t, &err), &err);
  if (t) {
    CHECK_INT(t->component_count, 1);
    CHECK_INT(t->boundary_loops, 1);
    CHECK_INT(t->euler, 1);
    CHECK(t->manifold);
    CHECK(t->oriented);
    gf_topology_free(t);
  }
  /* seams: mirrored, on the grid, and every mated border pixel of a 257^2
   * geometry image is the same surface point as its mate */
  gf_param_border *b = NULL;
  CHECK_OK(gf_param_border_find(out, &b, &err), &err);
  if (b) {
    CHECK(b->mirrored);
    CHECK_INT(b->seam_count, r.seam_pairs);
    CHECK(b->seam_step > 0 && r.seam_step % b->seam_step == 0);
    CHECK(ex.cut ? b->seam_count > 0 : b->seam_count == 0);
    double tol = 1e-9 * diag_of(out), worst = 0;
    long mated = 0;
    const uint32_t N = 257;
    for (long k = 0; k < 4 * (long)(N - 1); k++) {
      long mk = gf_param_border_mate_pixel(b, N, k);
      if (mk < 0)
        continue;
      mated++;
      double p[3], pm[3];
      border_point(out, b, (double)k / (N - 1), p);
      border_point(out, b, (double)mk / (N - 1), pm);
      double d = sqrt((p[0] - pm[0]) * (p[0] - pm[0]) + (p[1] - pm[1]) * (p[1] - pm[1]) +
                      (p[2] - pm[2]) * (p[2] - pm[2]));
      if (!(d <= worst))
        worst = d;
    }
    CHECK(worst <= tol);
    if (ex.cut && !ex.loops)
      CHECK_INT(mated, 4 * (N - 1)); /* closed: the whole border */
    if (worst > tol)
      fprintf(stderr, "  %s: mated pixels %.3g apart\n", name, worst);
    gf_param_border_free(b);
  }
  if (keep)
    *keep = out;
  else
    gf_mesh_free(out);
  gf_free(src);
  return r;
}

static gf_param_options quick(gf_param_method m) {
  gf_param_options o;
  memset(&o, 0, sizeof o);
  o.method = m;
  o.iterations = 4;
  o.augment = -1;
  return o;
}

static void synthetic_classes(void) {
  gf_param_options def;
  memset(&def, 0, sizeof def);
  struct {
    const char *name;
    gf_mesh *m;
    expect ex;
  } cases[] = {
      {"grid", gf_synth_grid(12, 9), {0, 1, 0}},
      {"hemisphere", gf_synth_hemisphere(12, 24), {0, 1, 0}},
      {"sphere", gf_synth_sphere(3), {0, 0, 1}},
      {"torus", gf_synth_torus(2, 0.6, 32, 16), {1, 0, 1}},
      {"double torus", gf_synth_holed_slab(2, 2), {2, 0, 1}},
      {"cube", gf_synth_cube(3), {0, 0, 1}},
      {"cylinder", gf_synth_cylinder(16, 6), {0, 2, 1}},
      {"box", gf_synth_holed_slab(0, 1), {0, 0, 1}},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    CHECK(cases[i].m != NULL);
    if (!cases[i].m)
      continue;
    check_run(cases[i].name, cases[i].m, &def, cases[i].ex, NULL);
    gf_mesh_free(cases[i].m);
  }
}

static gf_mesh *make(int nv, const double *P, int nf, const uint32_t *F) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  gf_mesh_create((size_t)nv, (size_t)nf, 0, &m, &err);
  memcpy(m->positions, P, (size_t)nv * 3 * sizeof(double));
  memcpy(m->faces, F, (size_t)nf * 3 * sizeof(uint32_t));
  return m;
}

/* The smallest meshes: a triangle (three border vertices: one edge is split
 * for a fourth corner), a tetrahedron (every two vertices are neighbours: an
 * edge is split so that the cut path has two edges), an octahedron. */
static void tiny_meshes(void) {
  const double tri[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const uint32_t tf[3] = {0, 1, 2};
  const double tet[12] = {1, 1, 1, -1, -1, 1, -1, 1, -1, 1, -1, -1};
  const uint32_t tt[12] = {0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2};
  const double oct[18] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  const uint32_t of[24] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  gf_param_options o;
  memset(&o, 0, sizeof o);
  gf_mesh *m = make(3, tri, 1, tf);
  expect disk = {0, 1, 0}, closed = {0, 0, 1};
  gf_param_report r = check_run("triangle", m, &o, disk, NULL);
  CHECK_INT(r.split_edges, 1);
  gf_mesh_free(m);
  m = make(4, tet, 4, tt);
  check_run("tetrahedron", m, &o, closed, NULL);
  gf_mesh_free(m);
  m = make(6, oct, 8, of);
  check_run("octahedron", m, &o, closed, NULL);
  gf_mesh_free(m);
}

/* A flat grid is mapped onto the square by the identity, whatever the
 * method, when its corners are fixed on the grid's corners. */
static void grid_identity(void) {
  gf_mesh *g = gf_synth_grid(10, 10);
  for (int m = GF_PARAM_CONFORMAL; m < GF_PARAM_METHOD_COUNT; m++) {
    gf_param_options o = quick((gf_param_method)m);
    o.fixed_corners = 1;
    o.corner_vertices[0] = 0;
    o.corner_vertices[1] = 10;
    o.corner_vertices[2] = 120;
    o.corner_vertices[3] = 110;
    gf_mesh *out = NULL;
    expect ex = {0, 1, 0};
    gf_param_report r = check_run(gf_param_method_name((gf_param_method)m), g, &o, ex, &out);
    CHECK_INT(r.method_used, m);
    if (!out)
      continue;
    double worst = 0;
    for (size_t v = 0; v < out->vertex_count; v++)
      for (int k = 0; k < 2; k++)
        worst = fmax(worst, fabs(out->uv[2 * v + k] - out->positions[3 * v + k]));
    CHECK(worst < 1e-6);
    if (worst >= 1e-6)
      fprintf(stderr, "  %s: grid off the identity by %g\n",
              gf_param_method_name((gf_param_method)m), worst);
    gf_mesh_free(out);
  }
  gf_mesh_free(g);
}

/* Every method on a curved disk and a closed surface; none leaves a file in
 * the working directory (CGAL 5.5's iterative authalic map has a debug dump
 * to last_solve.off compiled in, which param_cgal.cpp turns off). */
static void every_method(void) {
  gf_mesh *h = gf_synth_hemisphere(8, 16), *s = gf_synth_sphere(2);
  remove("last_solve.off");
  for (int m = GF_PARAM_CONFORMAL; m < GF_PARAM_METHOD_COUNT; m++) {
    gf_param_options o = quick((gf_param_method)m);
    expect eh = {0, 1, 0}, es = {0, 0, 1};
    check_run(gf_param_method_name((gf_param_method)m), h, &o, eh, NULL);
    check_run(gf_param_method_name((gf_param_method)m), s, &o, es, NULL);
  }
  FILE *dump = fopen("last_solve.off", "rb");
  CHECK(dump == NULL);
  if (dump)
    fclose(dump);
  gf_mesh_free(h);
  gf_mesh_free(s);
}

static void conformal_bounds(void) {
  gf_param_options o = quick(GF_PARAM_CONFORMAL);
  gf_mesh *h = gf_synth_hemisphere(24, 48), *s = gf_synth_sphere(4);
  expect eh = {0, 1, 0}, es = {0, 0, 1};
  gf_param_report rh = check_run("hemisphere", h, &o, eh, NULL);
  gf_param_report rs = check_run("sphere", s, &o, es, NULL);
  CHECK_INT(rh.method_used, GF_PARAM_CONFORMAL);
  CHECK_INT(rs.method_used, GF_PARAM_CONFORMAL);
  CHECK(rh.quality.qc_mean > 1 && rh.quality.qc_mean < HEMISPHERE_QC_MEAN);
  CHECK(rs.quality.qc_mean > 1 && rs.quality.qc_mean < SPHERE_QC_MEAN);
  if (!(rh.quality.qc_mean < HEMISPHERE_QC_MEAN) || !(rs.quality.qc_mean < SPHERE_QC_MEAN))
    fprintf(stderr, "  qc_mean: hemisphere %.4f, sphere %.4f\n", rh.quality.qc_mean,
            rs.quality.qc_mean);
  /* The default (stretch) trades angles for area: less area distortion. */
  gf_param_options d;
  memset(&d, 0, sizeof d);
  gf_param_report ds = check_run("sphere stretch", s, &d, es, NULL);
  CHECK(ds.quality.stretch_l2 < rs.quality.stretch_l2);
  CHECK(ds.quality.area_mean < rs.quality.area_mean);
  gf_mesh_free(h);
  gf_mesh_free(s);
}

/* Genus 0 cut along one path: its sides are right+top and left+bottom, its
 * leaves at (1,0) and (0,1) (clean corners for gf-gimage's diagonal), and
 * the mate of every border point (u, v) is (1 - v, 1 - u). */
static void genus0_reflection(void) {
  gf_mesh *s = gf_synth_sphere(3), *out = NULL;
  gf_param_options o = quick(GF_PARAM_STRETCH);
  expect es = {0, 0, 1};
  check_run("sphere", s, &o, es, &out);
  gf_error err = {0};
  gf_param_border *b = NULL;
  if (out)
    CHECK_OK(gf_param_border_find(out, &b, &err), &err);
  if (b) {
    CHECK_INT(b->seam_count, 1);
    if (b->seam_count == 1) {
      CHECK(b->seams[0].a0 == 1 && b->seams[0].b0 == 3 && b->seams[0].length == 2);
      CHECK_INT(b->seam_step, 1);
    }
    for (long k = 0; k < 4 * 64; k++)
      CHECK_INT(gf_param_border_mate_pixel(b, 65, k), (6 * 64 - k) % (4 * 64));
    /* and on the vertices themselves */
    size_t off = 0;
    for (size_t i = 0; i < b->count; i++) {
      const double *t = out->uv + 2 * (size_t)b->vertices[i];
      int found = 0;
      for (size_t j = 0; j < b->count && !found; j++) {
        const double *m = out->uv + 2 * (size_t)b->vertices[j];
        found = m[0] == 1 - t[1] && m[1] == 1 - t[0] &&
                !memcmp(out->positions + 3 * (size_t)b->vertices[i],
                        out->positions + 3 * (size_t)b->vertices[j], 3 * sizeof(double));
      }
      if (!found)
        off++;
    }
    CHECK_INT(off, 0);
    gf_param_border_free(b);
  }
  gf_mesh_free(out);
  gf_mesh_free(s);
}

static void seam_step_option(void) {
  gf_mesh *m = gf_synth_holed_slab(2, 2);
  gf_param_options o = quick(GF_PARAM_STRETCH);
  o.seam_step = 16;
  expect ex = {2, 0, 1};
  gf_param_report r = check_run("slab grid 16", m, &o, ex, NULL);
  CHECK(r.seam_step >= 16);
  o.seam_step = 12; /* not a power of two */
  gf_mesh *out = NULL;
  gf_error err = {0};
  CHECK_STATUS(gf_param_build(m, &o, &out, NULL, NULL, &err), GF_ERR_ARGUMENT);
  CHECK(out == NULL);
  gf_mesh_free(m);
}

static void determinism(void) {
  gf_mesh *m = gf_synth_torus(2, 0.7, 24, 12);
  gf_param_options o;
  memset(&o, 0, sizeof o);
  gf_mesh *a = NULL, *b = NULL;
  gf_error err = {0};
  o.threads = 1;
  CHECK_OK(gf_param_build(m, &o, &a, NULL, NULL, &err), &err);
  o.threads = 2;
  CHECK_OK(gf_param_build(m, &o, &b, NULL, NULL, &err), &err);
  if (a && b) {
    CHECK_INT(a->vertex_count, b->vertex_count);
    CHECK_INT(a->face_count, b->face_count);
    if (a->vertex_count == b->vertex_count && a->face_count == b->face_count) {
      CHECK(!memcmp(a->uv, b->uv, 2 * a->vertex_count * sizeof(double)));
      CHECK(!memcmp(a->positions, b->positions, 3 * a->vertex_count * sizeof(double)));
      CHECK(!memcmp(a->faces, b->faces, 3 * a->face_count * sizeof(uint32_t)));
    }
  }
  gf_mesh_free(a);
  gf_mesh_free(b);
  gf_mesh_free(m);
}

/* A mesh of tests/data: it is in the repository, so a missing or unreadable
 * file is a failure. */
static gf_mesh *read_mesh(const char *dir, const char *file) {
  const char *p = gf_test_path(dir, file);
  gf_mesh *m = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_read(p, NULL, &m, &err), &err);
  return m;
}

static void real_meshes(void) {
  struct {
    const char *file;
    expect ex;
  } cases[] = {
      {"disk-mountain.obj", {0, 1, 0}},   {"disk-mannequin-devil.off", {0, 1, 0}},
      {"closed-spot.obj", {0, 0, 1}},     {"genus-bob.obj", {1, 0, 1}},
      {"holes-face-mask.off", {0, 7, 1}},
  };
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    gf_mesh *m = read_mesh(GF_TEST_DATA, cases[i].file);
    if (!m)
      continue;
    gf_param_options o = quick(GF_PARAM_STRETCH);
    o.iterations = 2;
    gf_param_report r = check_run(cases[i].file, m, &o, cases[i].ex, NULL);
    CHECK_INT(r.faces, m->face_count);
    gf_mesh_free(m);
  }
  /* The default options on one real mesh, augmentation included. */
  gf_mesh *bob = read_mesh(GF_TEST_DATA, "genus-bob.obj");
  if (bob) {
    expect ex = {1, 0, 1};
    gf_param_report r = check_run("genus-bob default", bob, NULL, ex, NULL);
    CHECK_INT(r.method_used, GF_PARAM_STRETCH);
    CHECK(r.quality.stretch_l2 < 2.0);
    gf_mesh_free(bob);
  }
}

/* Genus 4, made in code (it stood in for a research-licence scan, which the
 * repository cannot hold): a four-holed slab with rounded creases, its
 * topology checked first, then cut to one disk with the quick options and
 * with the defaults (augmentation included). */
static void genus4(void) {
  gf_mesh *m = gf_synth_genus4(4, 3);
  CHECK(m != NULL);
  if (!m)
    return;
  gf_topology *t = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_topology(m, &t, &err), &err);
  if (t) {
    CHECK_INT(t->faces, 172 * 4 * 4);
    CHECK_INT(t->euler, -6);
    CHECK_INT(t->genus, 4);
    CHECK_INT(t->boundary_loops, 0);
    CHECK_INT(t->component_count, 1);
    CHECK(t->manifold && t->oriented);
    gf_topology_free(t);
  }
  expect ex = {4, 0, 1};
  gf_param_options o = quick(GF_PARAM_STRETCH);
  gf_param_report r = check_run("genus 4, quick", m, &o, ex, NULL);
  CHECK_INT(r.faces, m->face_count);
  r = check_run("genus 4, defaults", m, NULL, ex, NULL);
  CHECK_INT(r.method_used, GF_PARAM_STRETCH);
  gf_mesh_free(m);
}

static void expect_invalid(const gf_mesh *m, const gf_param_options *o, const char *needle) {
  gf_mesh *out = NULL;
  gf_error err = {0};
  uint32_t *src = NULL;
  CHECK_STATUS(gf_param_build(m, o, &out, &src, NULL, &err), GF_ERR_INVALID);
  CHECK(out == NULL && src == NULL);
  CHECK(strstr(err.message, needle) != NULL);
  if (!strstr(err.message, needle))
    fprintf(stderr, "  message: %s\n", err.message);
}

static gf_mesh *concat(const gf_mesh *a, const gf_mesh *b) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  gf_mesh_create(a->vertex_count + b->vertex_count, a->face_count + b->face_count, 0, &m, &err);
  if (!m)
    return NULL;
  memcpy(m->positions, a->positions, 3 * a->vertex_count * sizeof(double));
  memcpy(m->positions + 3 * a->vertex_count, b->positions, 3 * b->vertex_count * sizeof(double));
  memcpy(m->faces, a->faces, 3 * a->face_count * sizeof(uint32_t));
  for (size_t i = 0; i < 3 * b->face_count; i++)
    m->faces[3 * a->face_count + i] = b->faces[i] + (uint32_t)a->vertex_count;
  return m;
}

static void bad_input(void) {
  gf_param_options o = quick(GF_PARAM_STRETCH);
  /* NaN */
  gf_mesh *g = gf_synth_grid(4, 4);
  g->positions[3 * 7 + 1] = NAN;
  expect_invalid(g, &o, "non-finite");
  gf_mesh_free(g);
  /* a vertex index out of range */
  g = gf_synth_grid(4, 4);
  g->faces[5] = 1000;
  expect_invalid(g, &o, "names vertex");
  gf_mesh_free(g);
  /* zero-area faces: a vertex moved onto its neighbour */
  g = gf_synth_grid(4, 4);
  memcpy(g->positions + 3 * 6, g->positions + 3 * 7, 3 * sizeof(double));
  expect_invalid(g, &o, "zero area");
  gf_mesh_free(g);
  /* a pinched vertex: two triangles sharing one corner */
  gf_mesh *bow = NULL;
  gf_error err = {0};
  gf_mesh_create(5, 2, 0, &bow, &err);
  const double P[15] = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
  const uint32_t F[6] = {0, 1, 2, 0, 3, 4};
  memcpy(bow->positions, P, sizeof P);
  memcpy(bow->faces, F, sizeof F);
  expect_invalid(bow, &o, "non-manifold vertices");
  gf_mesh_free(bow);
  /* three faces on one edge */
  gf_mesh *fin = NULL;
  gf_mesh_create(5, 3, 0, &fin, &err);
  const double Q[15] = {0, 0, 0, 1, 0, 0, 0.5, 1, 0, 0.5, -1, 0, 0.5, 0, 1};
  const uint32_t G[9] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  memcpy(fin->positions, Q, sizeof Q);
  memcpy(fin->faces, G, sizeof G);
  expect_invalid(fin, &o, "non-manifold edges");
  gf_mesh_free(fin);
  /* one face wound the wrong way */
  gf_mesh *s = gf_synth_sphere(1);
  uint32_t t = s->faces[0];
  s->faces[0] = s->faces[1];
  s->faces[1] = t;
  expect_invalid(s, &o, "wound inconsistently");
  gf_mesh_free(s);
  /* several components, and --largest */
  gf_mesh *a = gf_synth_sphere(2), *b = gf_synth_grid(3, 3), *two = concat(b, a);
  expect_invalid(two, &o, "2 connected components");
  o.keep_largest = 1;
  expect ex = {0, 0, 1};
  gf_param_report r = check_run("largest", two, &o, ex, NULL);
  CHECK_INT(r.faces, a->face_count);
  CHECK_INT(r.input_components, 2);
  o.keep_largest = 0;
  gf_mesh_free(a);
  gf_mesh_free(b);
  gf_mesh_free(two);
  /* no faces */
  gf_mesh *empty = NULL;
  gf_mesh_create(3, 0, 0, &empty, &err);
  expect_invalid(empty, &o, "no faces");
  gf_mesh_free(empty);
  /* real dirty meshes */
  gf_mesh *wuson = read_mesh(GF_TEST_DATA, "dirty-wuson.obj");
  if (wuson) {
    expect_invalid(wuson, &o, "51 connected components");
    o.keep_largest = 1;
    expect_invalid(wuson, &o, "non-manifold vertices");
    o.keep_largest = 0;
    gf_mesh_free(wuson);
  }
  gf_mesh *spider = read_mesh(GF_TEST_DATA, "dirty-spider.obj");
  if (spider) {
    expect_invalid(spider, &o, "19 connected components");
    o.keep_largest = 1;
    gf_param_report rs = check_run("spider largest", spider, &o, ex, NULL);
    CHECK_INT(rs.faces, 98);
    gf_mesh_free(spider);
  }
  /* fixed corners on a closed mesh, or off the boundary */
  gf_mesh *sp = gf_synth_sphere(1), *out = NULL;
  gf_param_options f = quick(GF_PARAM_STRETCH);
  f.fixed_corners = 1;
  CHECK_STATUS(gf_param_build(sp, &f, &out, NULL, NULL, &err), GF_ERR_ARGUMENT);
  gf_mesh_free(sp);
  gf_mesh *gr = gf_synth_grid(4, 4);
  f.corner_vertices[0] = 0, f.corner_vertices[1] = 4, f.corner_vertices[2] = 6,
  f.corner_vertices[3] = 20; /* 6 is inside */
  CHECK_STATUS(gf_param_build(gr, &f, &out, NULL, NULL, &err), GF_ERR_ARGUMENT);
  f.corner_vertices[2] = 24; /* clockwise order */
  f.corner_vertices[1] = 20, f.corner_vertices[3] = 4;
  CHECK_STATUS(gf_param_build(gr, &f, &out, NULL, NULL, &err), GF_ERR_ARGUMENT);
  CHECK(out == NULL);
  gf_mesh_free(gr);
}

/* gf_param_measure on hand-made uv, including an exactly collinear triple
 * that a naive determinant gets wrong. */
static void measure(void) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  gf_mesh_create(4, 2, GF_MESH_UV, &m, &err);
  const double P[12] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};
  const double T[8] = {0, 0, 1, 0, 1, 1, 0, 1};
  const uint32_t F[6] = {0, 1, 2, 0, 2, 3};
  memcpy(m->positions, P, sizeof P);
  memcpy(m->uv, T, sizeof T);
  memcpy(m->faces, F, sizeof F);
  gf_param_quality q;
  CHECK_OK(gf_param_measure(m, &q, &err), &err);
  CHECK(q.has_uv && q.uv_in_unit_square);
  CHECK_INT(q.flipped_triangles, 0);
  CHECK_NEAR(q.qc_mean, 1, 1e-12);
  CHECK_NEAR(q.area_mean, 1, 1e-12);
  CHECK_NEAR(q.stretch_l2, 1, 1e-12);
  m->uv[4] = -0.5, m->uv[5] = 0.5; /* vertex 2 past the diagonal: triangle (0, 2, 3) flips */
  CHECK_OK(gf_param_measure(m, &q, &err), &err);
  CHECK_INT(q.flipped_triangles, 1);
  CHECK(!q.uv_in_unit_square);
  /* exactly collinear, with coordinates a naive determinant rounds */
  m->uv[0] = 0.5, m->uv[1] = 0.5, m->uv[2] = 12, m->uv[3] = 12, m->uv[4] = 24, m->uv[5] = 24;
  m->uv[6] = 0, m->uv[7] = 1;
  CHECK_OK(gf_param_measure(m, &q, &err), &err);
  CHECK_INT(q.degenerate_triangles, 1);
  m->uv[5] = nextafter(24, 25); /* a hair to the left: counter-clockwise */
  CHECK_OK(gf_param_measure(m, &q, &err), &err);
  CHECK_INT(q.degenerate_triangles, 0);
  CHECK_INT(q.flipped_triangles, 0);
  m->uv[5] = nextafter(24, 23);
  CHECK_OK(gf_param_measure(m, &q, &err), &err);
  CHECK_INT(q.flipped_triangles, 1);
  free(m->uv);
  m->uv = NULL;
  CHECK_OK(gf_param_measure(m, &q, &err), &err);
  CHECK(!q.has_uv);
  gf_mesh_free(m);
  /* the seam reader refuses meshes that are not on the square */
  gf_mesh *g = gf_synth_grid(3, 3);
  gf_param_border *b = NULL;
  CHECK_STATUS(gf_param_border_find(g, &b, &err), GF_ERR_INVALID);
  g->uv = calloc(2 * g->vertex_count, sizeof(double));
  for (size_t v = 0; v < g->vertex_count; v++) {
    g->uv[2 * v] = g->positions[3 * v] * 0.5 + 0.25; /* inside the square */
    g->uv[2 * v + 1] = g->positions[3 * v + 1] * 0.5 + 0.25;
  }
  CHECK_STATUS(gf_param_border_find(g, &b, &err), GF_ERR_INVALID);
  CHECK(b == NULL);
  gf_mesh_free(g);
  /* names */
  int ok;
  for (int i = 0; i < GF_PARAM_METHOD_COUNT; i++) {
    CHECK_INT(gf_param_method_from_name(gf_param_method_name((gf_param_method)i), &ok), i);
    CHECK(ok);
  }
  gf_param_method_from_name("arap", &ok);
  CHECK(!ok);
}

/* The one reader of the seam layout (gf/param.h), shared with gf-gimage:
 * the perimeter coordinate of each side, corners, the tolerance, and the
 * seam step of a coordinate. */
static void seam_reader(void) {
  double s = -1;
  CHECK(gf_param_border_sigma(0.25, 0, 0, &s) && s == 0.25);
  CHECK(gf_param_border_sigma(1, 0.5, 0, &s) && s == 1.5);
  CHECK(gf_param_border_sigma(0.75, 1, 0, &s) && s == 2.25);
  CHECK(gf_param_border_sigma(0, 0.125, 0, &s) && s == 3.875);
  CHECK(gf_param_border_sigma(0, 0, 0, &s) && s == 0);
  CHECK(gf_param_border_sigma(1, 0, 0, &s) && s == 1);
  CHECK(gf_param_border_sigma(1, 1, 0, &s) && s == 2);
  CHECK(gf_param_border_sigma(0, 1, 0, &s) && s == 3);
  s = -1;
  CHECK(!gf_param_border_sigma(0.5, 0.5, 0, &s) && s == -1); /* interior */
  CHECK(!gf_param_border_sigma(1.5, 0, 0, &s));              /* outside the square */
  CHECK(!gf_param_border_sigma(NAN, 0, 0, &s));
  CHECK(!gf_param_border_sigma(0.5, 1e-12, 0, &s));          /* exact: off the border */
  CHECK(gf_param_border_sigma(0.5, 1e-12, 1e-9, &s) && s == 0.5);
  CHECK(gf_param_border_sigma(-1e-12, 0.5, 1e-9, &s) && s == 3.5);
  CHECK_INT(gf_param_seam_step_of(0, 0, 24), 1);
  CHECK_INT(gf_param_seam_step_of(4, 0, 24), 1);
  CHECK_INT(gf_param_seam_step_of(2.5, 0, 24), 2);
  CHECK_INT(gf_param_seam_step_of(3.0 / 32, 0, 24), 32);
  CHECK_INT(gf_param_seam_step_of(1.0 / 3, 0, 24), 0);
  CHECK_INT(gf_param_seam_step_of(1.0 / 64, 0, 5), 0); /* beyond 2^5 */
  CHECK_INT(gf_param_seam_step_of(0.25 + 1e-12, 1e-9, 16), 4);
}

int main(void) {
  measure();
  synthetic_classes();
  tiny_meshes();
  grid_identity();
  every_method();
  conformal_bounds();
  genus0_reflection();
  seam_step_option();
  seam_reader();
  determinism();
  real_meshes();
  genus4();
  bad_input();
  return gf_test_finish("test_param");
}
