/* Degenerate input for gf_param_build (issue 8): zero-area faces (rejected,
 * named), slivers and needles, near-duplicate vertices, a vertex of valence
 * 1000, nearly flat regions, sharp creases and folds, one huge triangle among
 * many tiny ones. Each accepted case asserts, beside the report: zero flipped
 * and zero zero-area uv triangles counted independently here (orientation in
 * double, which is exact in sign for uv on the 2^-24 grid... within the
 * ranges used: see orient below), uv in [0,1]^2, one disk, the output
 * positions equal to the input's, and a report that names the solver used
 * and whether it fell back (method_used == method exactly when fallback is
 * 0; method_flips > 0 when it is 1; --no-fallback then fails with
 * GF_ERR_NUMERIC). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "gf/param.h"
#include "synthetic.h"
#include "test_support.h"

/* uv are multiples of 2^-24 in [0,1]: their differences have at most 25
 * significant bits, products at most 50, so this determinant is exact in
 * double and its sign is the exact orientation. */
static double orient(const double *a, const double *b, const double *c) {
  return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

typedef struct outcome {
  int ok;
  gf_param_report rep;
  size_t flips, zero, outside;
  int disk;
} outcome;

static outcome check_param(const char *name, const gf_mesh *m, gf_param_method method) {
  outcome o;
  memset(&o, 0, sizeof o);
  gf_param_options opt = {0};
  opt.method = method;
  opt.threads = 1;
  gf_mesh *out = NULL;
  uint32_t *src = NULL;
  gf_error err = {0};
  gf_status st = gf_param_build(m, &opt, &out, &src, &o.rep, &err);
  CHECK_OK(st, &err);
  if (st != GF_OK) {
    printf("%-22s FAILED: %s\n", name, err.message);
    return o;
  }
  o.ok = 1;
  for (size_t f = 0; f < out->face_count; f++) {
    const uint32_t *t = out->faces + 3 * f;
    double a = orient(out->uv + 2 * t[0], out->uv + 2 * t[1], out->uv + 2 * t[2]);
    if (a < 0)
      o.flips++;
    if (a == 0)
      o.zero++;
  }
  for (size_t v = 0; v < out->vertex_count; v++)
    for (int k = 0; k < 2; k++)
      if (!(out->uv[2 * v + k] >= 0 && out->uv[2 * v + k] <= 1))
        o.outside++;
  /* Output positions: the input vertex's, bit for bit (midpoints excepted). */
  size_t moved = 0;
  for (size_t v = 0; v < out->vertex_count; v++)
    if (src[v] != UINT32_MAX &&
        memcmp(out->positions + 3 * v, m->positions + 3 * (size_t)src[v], 24) != 0)
      moved++;
  CHECK_INT(moved, 0);
  gf_topology *topo = NULL;
  CHECK_OK(gf_mesh_topology(out, &topo, &err), &err);
  if (topo) {
    o.disk = topo->component_count == 1 && topo->boundary_loops == 1 && topo->euler == 1;
    gf_topology_free(topo);
  }
  printf("%-22s %6zu faces: %-10s%s%-10s flips %zu/%zu (report %zu), zero %zu, qc_max %.3g, "
         "area_max %.3g, iterations %d, %.3f s\n",
         name, m->face_count, gf_param_method_name(o.rep.method),
         o.rep.fallback ? " -> fallback " : " used      ", gf_param_method_name(o.rep.method_used),
         o.flips, out->face_count, o.rep.quality.flipped_triangles, o.zero, o.rep.quality.qc_max,
         o.rep.quality.area_max, o.rep.iterations, o.rep.seconds);
  /* The report names the solver, and says whether it fell back. */
  CHECK(o.rep.method != GF_PARAM_METHOD_DEFAULT);
  CHECK(o.rep.method_used > GF_PARAM_METHOD_DEFAULT && o.rep.method_used < GF_PARAM_METHOD_COUNT);
  CHECK_INT(o.rep.fallback, o.rep.method_used != o.rep.method);
  if (o.rep.fallback) {
    CHECK(o.rep.method_flips > 0);
    /* The documented fallback is bijective by construction. */
    CHECK(o.rep.method_used == GF_PARAM_MEAN_VALUE || o.rep.method_used == GF_PARAM_TUTTE);
    opt.no_fallback = 1;
    gf_mesh *again = NULL;
    CHECK_STATUS(gf_param_build(m, &opt, &again, NULL, NULL, &err), GF_ERR_NUMERIC);
    CHECK(again == NULL);
    gf_mesh_free(again);
  } else {
    CHECK_INT(o.rep.method_flips, 0);
  }
  CHECK_INT(o.flips, 0);
  CHECK_INT(o.zero, 0);
  CHECK_INT(o.outside, 0);
  CHECK_INT(o.rep.quality.flipped_triangles, 0);
  CHECK_INT(o.rep.quality.degenerate_triangles, 0);
  CHECK(o.disk);
  CHECK(isfinite(o.rep.quality.qc_mean) && isfinite(o.rep.quality.qc_max));
  gf_mesh_free(out);
  gf_free(src);
  return o;
}

/* Each case through the default method and the two that can flip. */
static void check_all(const char *name, gf_mesh *m) {
  CHECK(m != NULL);
  if (!m)
    return;
  char label[64];
  static const gf_param_method methods[] = {GF_PARAM_METHOD_DEFAULT, GF_PARAM_CONFORMAL,
                                            GF_PARAM_LSCM};
  static const char *tags[] = {"", "/conformal", "/lscm"};
  for (int i = 0; i < 3; i++) {
    snprintf(label, sizeof label, "%s%s", name, tags[i]);
    check_param(label, m, methods[i]);
  }
  gf_mesh_free(m);
}

/* ---- Cases --------------------------------------------------------------- */

static gf_mesh *grid(int n) {
  return gf_synth_grid(n, n);
}

/* A zero-area face is rejected, its count and first index named. */
static void test_zero_area(void) {
  gf_mesh *m = grid(6);
  /* Move an interior vertex onto the midpoint of the other two corners of
   * one of its faces: that face has zero area, nothing else changes. */
  uint32_t v = 3 * 7 + 3, a = 0, b = 0;
  for (size_t f = 0; f < m->face_count; f++) {
    const uint32_t *t = m->faces + 3 * f;
    for (int e = 0; e < 3; e++)
      if (t[e] == v) {
        a = t[(e + 1) % 3];
        b = t[(e + 2) % 3];
      }
    if (a != b)
      break;
  }
  for (int k = 0; k < 3; k++)
    m->positions[3 * v + k] = 0.5 * (m->positions[3 * a + k] + m->positions[3 * b + k]);
  gf_mesh_defects d;
  gf_error err = {0};
  CHECK_OK(gf_mesh_validate(m, &d, &err), &err);
  CHECK(d.zero_area_faces >= 1);
  gf_mesh *out = NULL;
  gf_param_options opt = {0};
  CHECK_STATUS(gf_param_build(m, &opt, &out, NULL, NULL, &err), GF_ERR_INVALID);
  CHECK(out == NULL);
  CHECK(strstr(err.message, "zero-area") != NULL || strstr(err.message, "zero area") != NULL);
  printf("zero-area: rejected: %s\n", err.message);
  gf_mesh_free(m);
}

/* Slivers: a column of grid vertices pushed to within 1e-5 of the next
 * column, so the faces between are slivers of aspect ~1e4 (area well above
 * the 1e-12 diag^2 threshold). */
static gf_mesh *slivers(void) {
  int n = 16;
  gf_mesh *m = grid(n);
  for (int j = 0; j <= n; j++) {
    size_t v = (size_t)j * (n + 1) + 8;
    m->positions[3 * v] = 9.0 / n - 1e-5;
  }
  return m;
}

/* Needles: a row of vertices pulled far out in z turns the quads around it
 * into long thin needles. */
static gf_mesh *needles(void) {
  int n = 16;
  gf_mesh *m = grid(n);
  for (int i = 0; i <= n; i++)
    m->positions[3 * ((size_t)8 * (n + 1) + i) + 2] = 50.0;
  return m;
}

/* Near-duplicate vertices: pairs of vertices 1e-7 apart (a folded zig-zag
 * of the grid's middle column). */
static gf_mesh *near_duplicates(void) {
  int n = 16;
  gf_mesh *m = grid(n);
  for (int j = 0; j <= n; j++) {
    size_t v = (size_t)j * (n + 1) + 8, w = v + 1;
    m->positions[3 * v] = m->positions[3 * w] - 1e-7;
    m->positions[3 * v + 2] = 1e-7 * (j & 1);
  }
  return m;
}

/* A vertex of valence 1000: a flat fan (a disk whose centre is interior),
 * and a cone closed by a second fan (genus 0, two valence-1000 poles). */
static gf_mesh *fan(int k, int closed) {
  gf_mesh *m = NULL;
  size_t nv = (size_t)k + 1 + (closed ? 1 : 0), nf = (size_t)k * (closed ? 2 : 1);
  if (gf_mesh_create(nv, nf, 0, &m, NULL) != GF_OK)
    return NULL;
  m->positions[0] = m->positions[1] = 0;
  m->positions[2] = closed ? 1 : 0;
  for (int i = 0; i < k; i++) {
    double a = 2 * 3.14159265358979323846 * i / k;
    m->positions[3 * (1 + i)] = cos(a);
    m->positions[3 * (1 + i) + 1] = sin(a);
    m->positions[3 * (1 + i) + 2] = 0;
    uint32_t *f = m->faces + 3 * i;
    f[0] = 0;
    f[1] = 1 + i;
    f[2] = 1 + (i + 1) % k;
    if (closed) {
      uint32_t *g = m->faces + 3 * (k + i);
      g[0] = (uint32_t)k + 1;
      g[1] = 1 + (i + 1) % k;
      g[2] = 1 + i;
    }
  }
  if (closed) {
    double *p = m->positions + 3 * (k + 1);
    p[0] = p[1] = 0;
    p[2] = -1;
  }
  return m;
}

/* Nearly flat: a sphere flattened to a thickness of 1e-6 (a closed surface
 * whose two sides are 1e-6 apart). */
static gf_mesh *nearly_flat(void) {
  gf_mesh *m = gf_synth_sphere(3);
  for (size_t v = 0; m && v < m->vertex_count; v++)
    m->positions[3 * v + 2] *= 1e-6;
  return m;
}

/* A grid bumped by noise of 1e-9: a nearly flat disk with tiny creases. */
static gf_mesh *noisy_flat(void) {
  gf_mesh *m = grid(24);
  uint64_t s = 3;
  for (size_t v = 0; m && v < m->vertex_count; v++) {
    s = s * 6364136223846793005ull + 1442695040888963407ull;
    m->positions[3 * v + 2] = 1e-9 * ((double)(s >> 11) / 9007199254740992.0 - 0.5);
  }
  return m;
}

/* A sharp crease: the grid folded back on itself along its middle column to
 * within 1 degree (a hairpin), and the cube's corners. */
static gf_mesh *hairpin(void) {
  int n = 16;
  gf_mesh *m = grid(n);
  double fold = 179.0 * 3.14159265358979323846 / 180.0;
  for (size_t v = 0; m && v < m->vertex_count; v++) {
    double x = m->positions[3 * v] - 0.5;
    if (x > 0) {
      m->positions[3 * v] = 0.5 + x * cos(fold);
      m->positions[3 * v + 2] = x * sin(fold);
    }
  }
  return m;
}

/* One huge triangle among many tiny ones: a fine 24x24 grid of the unit
 * square plus one vertex 1e4 away, joined to one boundary edge. */
static gf_mesh *huge_among_tiny(void) {
  int n = 24;
  gf_mesh *g = grid(n), *m = NULL;
  if (!g)
    return NULL;
  if (gf_mesh_create(g->vertex_count + 1, g->face_count + 1, 0, &m, NULL) != GF_OK) {
    gf_mesh_free(g);
    return NULL;
  }
  memcpy(m->positions, g->positions, 24 * g->vertex_count);
  memcpy(m->faces, g->faces, 12 * g->face_count);
  double *p = m->positions + 3 * g->vertex_count;
  p[0] = 0.5;
  p[1] = -1e4;
  p[2] = 0;
  /* The bottom boundary edge (0,0)-(1,0) of the grid runs from vertex 0 to 1
   * inside face 0 (counter-clockwise from above); the new face uses it the
   * other way. */
  uint32_t *f = m->faces + 3 * g->face_count;
  f[0] = 1;
  f[1] = 0;
  f[2] = (uint32_t)g->vertex_count;
  /* Orientation: make it consistent with the face that holds edge 0->1. */
  for (size_t i = 0; i < g->face_count; i++) {
    const uint32_t *t = g->faces + 3 * i;
    for (int e = 0; e < 3; e++)
      if (t[e] == 1 && t[(e + 1) % 3] == 0) {
        f[0] = 0;
        f[1] = 1;
      }
  }
  gf_mesh_free(g);
  return m;
}

int main(void) {
  test_zero_area();
  check_all("slivers", slivers());
  check_all("needles", needles());
  check_all("near-duplicates", near_duplicates());
  check_all("fan-1000", fan(1000, 0));
  check_all("double-cone-1000", fan(1000, 1));
  check_all("nearly-flat-sphere", nearly_flat());
  check_all("noisy-flat", noisy_flat());
  check_all("hairpin-179", hairpin());
  check_all("cube", gf_synth_cube(4));
  check_all("huge-among-tiny", huge_among_tiny());
  return gf_test_finish("test_stress_param");
}
