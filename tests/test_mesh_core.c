/* Unit tests of the mesh core: topology on meshes whose answer is known
 * exactly, and each defect counter on a mesh made to have it. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "synthetic.h"
#include "test_support.h"

static gf_topology *topo(const gf_mesh *m) {
  gf_topology *t = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_topology(m, &t, &err), &err);
  return t;
}

static void check_topology(gf_mesh *m, size_t comps, size_t loops, long euler, long genus,
                           int manifold) {
  CHECK(m != NULL);
  if (!m) return;
  gf_topology *t = topo(m);
  if (!t) return;
  CHECK_INT(t->component_count, comps);
  CHECK_INT(t->boundary_loops, loops);
  CHECK_INT(t->euler, euler);
  CHECK_INT(t->genus, genus);
  CHECK_INT(t->manifold, manifold);
  CHECK_INT(t->vertices - t->edges + t->faces, euler);
  gf_topology_free(t);
  gf_mesh_free(m);
}

static gf_mesh *mesh_from(size_t nv, const double *p, size_t nf, const uint32_t *f) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_create(nv, nf, 0, &m, &err), &err);
  memcpy(m->positions, p, nv * 3 * sizeof *p);
  memcpy(m->faces, f, nf * 3 * sizeof *f);
  return m;
}

static void test_synthetic_topology(void) {
  check_topology(gf_synth_grid(7, 5), 1, 1, 1, 0, 1);
  check_topology(gf_synth_sphere(2), 1, 0, 2, 0, 1);
  check_topology(gf_synth_hemisphere(6, 12), 1, 1, 1, 0, 1);
  check_topology(gf_synth_torus(2, 0.5, 16, 8), 1, 0, 0, 1, 1);
  check_topology(gf_synth_cylinder(12, 4), 1, 2, 0, 0, 1);
  check_topology(gf_synth_cube(3), 1, 0, 2, 0, 1);
  check_topology(gf_synth_holed_slab(0, 2), 1, 0, 2, 0, 1);
  check_topology(gf_synth_holed_slab(2, 2), 1, 0, -2, 2, 1);
  check_topology(gf_synth_holed_slab(3, 1), 1, 0, -4, 3, 1);
}

static void test_orientation(void) {
  gf_mesh *m = gf_synth_sphere(1);
  gf_topology *t = topo(m);
  CHECK(t && t->oriented && t->inconsistent_edges == 0);
  gf_topology_free(t);
  /* Flip one face: its three edges now run the same way as their neighbours'. */
  uint32_t s = m->faces[0];
  m->faces[0] = m->faces[1];
  m->faces[1] = s;
  t = topo(m);
  CHECK(t && !t->oriented);
  CHECK_INT(t->inconsistent_edges, 3);
  CHECK_INT(t->boundary_loops, 0);
  CHECK_INT(t->genus, 0);
  gf_topology_free(t);
  gf_mesh_free(m);
}

static void test_pinched_and_nonmanifold(void) {
  /* Two triangles sharing only vertex 0: one component, two loops, pinched. */
  const double p[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0};
  const uint32_t f[] = {0, 1, 2, 0, 3, 4};
  gf_mesh *m = mesh_from(5, p, 2, f);
  gf_topology *t = topo(m);
  CHECK_INT(t->component_count, 1);
  CHECK_INT(t->boundary_loops, 2);
  CHECK_INT(t->nonmanifold_vertices, 1);
  CHECK_INT(t->nonmanifold_edges, 0);
  CHECK_INT(t->manifold, 0);
  CHECK_INT(t->genus, -1);
  gf_topology_free(t);
  gf_mesh_free(m);

  /* Three triangles on one edge. */
  const double q[] = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1};
  const uint32_t g[] = {0, 1, 2, 1, 0, 3, 0, 1, 4};
  m = mesh_from(5, q, 3, g);
  t = topo(m);
  CHECK_INT(t->nonmanifold_edges, 1);
  CHECK_INT(t->manifold, 0);
  CHECK_INT(t->edges, 7);
  gf_topology_free(t);
  gf_mesh_free(m);
}

static void test_components(void) {
  gf_mesh *a = gf_synth_sphere(1), *b = gf_synth_torus(3, 1, 8, 6);
  gf_mesh *m = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_create(a->vertex_count + b->vertex_count, a->face_count + b->face_count, 0, &m, &err), &err);
  memcpy(m->positions, b->positions, 3 * b->vertex_count * sizeof(double));
  memcpy(m->positions + 3 * b->vertex_count, a->positions, 3 * a->vertex_count * sizeof(double));
  memcpy(m->faces, b->faces, 3 * b->face_count * sizeof(uint32_t));
  for (size_t i = 0; i < 3 * a->face_count; i++)
    m->faces[3 * b->face_count + i] = a->faces[i] + (uint32_t)b->vertex_count;
  gf_topology *t = topo(m);
  CHECK_INT(t->component_count, 2);
  /* Largest first: the sphere (80 faces) before the torus (96)? 96 > 80. */
  CHECK_INT(t->components[0].faces, b->face_count);
  CHECK_INT(t->components[0].genus, 1);
  CHECK_INT(t->components[1].genus, 0);
  CHECK_INT(t->genus, 1);
  CHECK_NEAR(t->components[1].area, 4 * 3.14159265, 1.0);
  gf_mesh *c = NULL;
  uint32_t *map = NULL;
  CHECK_OK(gf_mesh_extract_component(m, t, 1, &c, &map, &err), &err);
  CHECK_INT(c->face_count, a->face_count);
  CHECK_INT(c->vertex_count, a->vertex_count);
  CHECK(map[0] >= b->vertex_count);
  CHECK(memcmp(c->positions, m->positions + 3 * (size_t)map[0], 3 * sizeof(double)) == 0);
  gf_topology *tc = topo(c);
  CHECK_INT(tc->component_count, 1);
  CHECK_INT(tc->euler, 2);
  gf_topology_free(tc);
  gf_mesh_free(c);
  CHECK_STATUS(gf_mesh_extract_component(m, t, 2, &c, NULL, &err), GF_ERR_ARGUMENT);
  CHECK(c == NULL);
  gf_free(map);
  gf_topology_free(t);
  gf_mesh_free(m);
  gf_mesh_free(a);
  gf_mesh_free(b);
}

static void test_defects(void) {
  /* A grid with every defect planted once. */
  gf_mesh *g = gf_synth_grid(4, 4);
  gf_mesh *m = NULL;
  gf_error err = {0};
  size_t nv = g->vertex_count, nf = g->face_count;
  CHECK_OK(gf_mesh_create(nv + 3, nf + 4, GF_MESH_UV, &m, &err), &err);
  memcpy(m->positions, g->positions, 3 * nv * sizeof(double));
  memcpy(m->faces, g->faces, 3 * nf * sizeof(uint32_t));
  /* vertex nv: NaN, unreferenced; nv+1: copy of vertex 0, referenced; nv+2: unreferenced */
  m->positions[3 * nv] = NAN;
  memcpy(m->positions + 3 * (nv + 1), m->positions, 3 * sizeof(double));
  m->uv[0] = INFINITY;
  uint32_t extra[4][3] = {{0, 1, 99}, {2, 2, 3}, {g->faces[3], g->faces[4], g->faces[5]},
                          {(uint32_t)nv + 1, 1, 2}};
  /* The last one is collinear: vertices 0(copy), 1, 2 lie on y = 0. */
  memcpy(m->faces + 3 * nf, extra, sizeof extra);
  gf_mesh_defects d;
  CHECK_OK(gf_mesh_validate(m, &d, &err), &err);
  CHECK_INT(d.nonfinite_vertices, 1);
  CHECK_INT(d.nonfinite_attributes, 1);
  CHECK_INT(d.out_of_range_indices, 1);
  CHECK_INT(d.repeated_index_faces, 1);
  CHECK_INT(d.zero_area_faces, 2);
  CHECK_INT(d.duplicate_faces, 1);
  CHECK_INT(d.unreferenced_vertices, 2);
  CHECK_INT(d.duplicate_vertices, 1);
  CHECK(d.nonmanifold_edges >= 1); /* the duplicated face doubles up edges */
  CHECK_STATUS(gf_mesh_require(m, GF_REQUIRE_FINITE, "planted.obj", &err), GF_ERR_INVALID);
  CHECK(strstr(err.message, "planted.obj: 1 vertices with NaN") != NULL);
  CHECK_STATUS(gf_mesh_require(m, GF_REQUIRE_MANIFOLD, "planted.obj", &err), GF_ERR_INVALID);
  CHECK(strstr(err.message, "non-manifold") != NULL);
  CHECK_STATUS(gf_mesh_require(m, GF_REQUIRE_VALID_INDICES, "planted.obj", &err), GF_ERR_INVALID);
  CHECK(strstr(err.message, "1 face indices out of range") != NULL);
  gf_mesh_free(m);

  /* A clean mesh passes everything. */
  CHECK_OK(gf_mesh_require(g, GF_REQUIRE_BASIC | GF_REQUIRE_NO_ZERO_AREA |
                                  GF_REQUIRE_NO_DUPLICATE_FACES | GF_REQUIRE_MANIFOLD |
                                  GF_REQUIRE_ORIENTED, "grid", &err), &err);
  CHECK_STATUS(gf_mesh_require(g, GF_REQUIRE_UV, "grid", &err), GF_ERR_INVALID);
  CHECK(strstr(err.message, "no uv") != NULL);
  gf_mesh_free(g);
}

static void test_create_limits(void) {
  gf_mesh *m = NULL;
  gf_error err = {0};
  CHECK_STATUS(gf_mesh_create(GF_MESH_MAX_ELEMENTS + 1, 1, 0, &m, &err), GF_ERR_LIMIT);
  CHECK(m == NULL);
  CHECK(strstr(err.message, "limit") != NULL);
  CHECK_OK(gf_mesh_create(0, 0, GF_MESH_UV | GF_MESH_NORMAL | GF_MESH_COLOR, &m, &err), &err);
  double lo[3], hi[3];
  CHECK_INT(gf_mesh_bounds(m, lo, hi), 0);
  gf_topology *t = topo(m);
  CHECK_INT(t->component_count, 0);
  gf_topology_free(t);
  gf_mesh_free(m);
  gf_mesh_free(NULL);
  gf_topology_free(NULL);
  CHECK(strcmp(gf_status_string(GF_ERR_FORMAT), "corrupt or truncated data") == 0);
  CHECK(strcmp(gf_version(), GF_VERSION_STRING) == 0);
  gf_error_set(&err, GF_ERR_IO, "line one\nline two");
  CHECK(strchr(err.message, '\n') == NULL);
  gf_error_prefix(&err, "file.obj");
  CHECK(strncmp(err.message, "file.obj: line one", 18) == 0);
}

int main(void) {
  test_synthetic_topology();
  test_orientation();
  test_pinched_and_nonmanifold();
  test_components();
  test_defects();
  test_create_limits();
  return gf_test_finish("test_mesh_core");
}
