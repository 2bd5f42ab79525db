/* Geometry images from parameterized meshes: exactness at vertices, the
 * seam contract (watertight images of closed meshes), error falling with N,
 * determinism over thread counts, and the errors bad input must get. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/gimage.h"
#include "test_gimage_meshes.h"
#include "test_support.h"

static gf_gimage *make(const gf_mesh *m, uint32_t n, int threads, gf_gimage_report *rep) {
  gf_gimage_options o = {0};
  o.size = n;
  o.threads = threads;
  gf_gimage *g = NULL;
  gf_error err = {0};
  CHECK_OK(gf_gimage_build(m, &o, &g, rep, &err), &err);
  return g;
}

static void check_topology(const gf_gimage *g, int closed, const char *what) {
  gf_gimage_topology t;
  gf_error err = {0};
  CHECK_OK(gf_gimage_topology_of(g, &t, &err), &err);
  if (closed) {
    CHECK_INT(t.boundary_edges, 0);
    CHECK_INT(t.nonmanifold_edges, 0);
    CHECK_INT(t.inconsistent_edges, 0);
  }
  if (t.boundary_edges || t.nonmanifold_edges)
    printf("%s: %zu boundary, %zu non-manifold edges, %zu degenerate triangles\n", what,
           t.boundary_edges, t.nonmanifold_edges, t.degenerate_triangles);
}

/* Every input vertex on a pixel comes back exactly (as float). */
static void test_vertices_exact(void) {
  gf_mesh *m = gimage_synth_torus(16, 0);
  gf_gimage_report rep;
  gf_gimage *g = make(m, 33, 0, &rep);
  int exact = 1;
  for (int j = 0; j <= 16; j++)
    for (int i = 0; i <= 16; i++) {
      size_t v = (size_t)j * 17 + i, p = (size_t)(2 * j) * 33 + 2 * i;
      for (int k = 0; k < 3; k++)
        if (g->positions[3 * p + k] != (float)m->positions[3 * v + k])
          exact = 0;
    }
  CHECK(exact);
  CHECK_INT(rep.snapped_pixels, 17 * 17);
  CHECK_INT(rep.outside_pixels, 0);
  CHECK_NEAR(rep.uv_area, 1.0, 1e-12);
  /* Between vertices: the midpoint of a mesh edge is interpolated. */
  size_t p = (size_t)0 * 33 + 1, a = 0, b = 1;
  for (int k = 0; k < 3; k++)
    CHECK_NEAR(g->positions[3 * p + k], 0.5 * (m->positions[3 * a + k] + m->positions[3 * b + k]),
               1e-6);
  /* Normals are unit length. */
  double worst = 0;
  for (size_t i = 0; i < 33 * 33; i++) {
    const float *q = g->normals + 3 * i;
    double l = sqrt((double)q[0] * q[0] + (double)q[1] * q[1] + (double)q[2] * q[2]);
    if (fabs(l - 1) > worst)
      worst = fabs(l - 1);
  }
  CHECK(worst < 1e-6);
  gf_gimage_free(g);
  gf_mesh_free(m);
}

static void test_watertight(void) {
  gf_mesh *m = gimage_synth_torus(12, 0);
  gf_gimage_report rep;
  /* 12 does not divide 32: vertices fall between pixels, the seam is still on
   * pixels (L = 1). */
  gf_gimage *g = make(m, 33, 0, &rep);
  CHECK_INT(rep.seam_step, 1);
  CHECK_INT(rep.seam_segments, 2);
  CHECK_INT(rep.seam_segments_copied, 2);
  CHECK(rep.seam_aligned);
  CHECK_INT(rep.open_boundary_edges, 0);
  /* bottom and right rows (32 + 32 pixels plus the corners' images) */
  CHECK(rep.seam_pixels >= 64);
  check_topology(g, 1, "torus 33");
  /* The four corners are one point. */
  size_t c[4] = {0, 32, 32 * 33, 32 * 33 + 32};
  for (int i = 1; i < 4; i++)
    CHECK(memcmp(g->positions + 3 * c[0], g->positions + 3 * c[i], 12) == 0);
  gf_gimage_free(g);
  gf_mesh_free(m);

  /* Octahedral sphere: nodes at the corners, leaves mid-side, L = 2. */
  m = gimage_synth_sphere(16);
  g = make(m, 33, 2, &rep);
  CHECK_INT(rep.seam_step, 2);
  CHECK_INT(rep.seam_segments, 4);
  CHECK_INT(rep.seam_segments_copied, 4);
  CHECK(rep.seam_aligned);
  CHECK(rep.seam_max_gap < 1e-6);
  check_topology(g, 1, "sphere 33");
  gf_gimage_free(g);
  /* N - 1 odd: the leaves fall between pixels, but the mirror still maps
   * pixels onto pixels and the copies fold onto each other there: closed. */
  g = make(m, 28, 2, &rep);
  CHECK_INT(rep.seam_segments_copied, 4);
  CHECK(rep.seam_aligned);
  check_topology(g, 1, "sphere 28");
  gf_gimage_free(g);
  gf_gimage_topology t;
  gf_error err = {0};
  uint32_t step = 0;
  CHECK_OK(gf_gimage_seam_step(m, &step, &err), &err);
  CHECK_INT(step, 2);
  gf_mesh_free(m);

  /* Torus with its cut's node in the middle of each side (L = 2). Here the
   * corners (1,0) and (0,1) are mates inside a segment, and the image's
   * diagonal cuts a triangle of three border pixels off each: the same three
   * points twice, one edge with four triangles (formats/gimage.md, "Layout"). */
  m = gimage_synth_torus(16, 1);
  g = make(m, 33, 2, &rep);
  CHECK_INT(rep.seam_step, 2);
  CHECK_INT(rep.seam_segments, 2);
  CHECK(rep.seam_aligned);
  CHECK_OK(gf_gimage_topology_of(g, &t, &err), &err);
  CHECK_INT(t.boundary_edges, 0);
  CHECK_INT(t.nonmanifold_edges, 1);
  gf_gimage_free(g);
  /* N - 1 odd: the node falls between pixels and leaves a hole. */
  g = make(m, 32, 2, &rep);
  CHECK(!rep.seam_aligned);
  CHECK_OK(gf_gimage_topology_of(g, &t, &err), &err);
  CHECK(t.boundary_edges > 0);
  gf_gimage_free(g);
  gf_mesh_free(m);

  /* A disk has no seam: its border stays open. */
  m = gimage_synth_disk(10);
  g = make(m, 17, 1, &rep);
  CHECK_INT(rep.seam_segments, 0);
  CHECK_INT(rep.open_boundary_edges, 40);
  CHECK(rep.seam_aligned);
  CHECK_OK(gf_gimage_topology_of(g, &t, &err), &err);
  CHECK_INT(t.boundary_edges, 4 * 16);
  CHECK_INT(t.nonmanifold_edges, 0);
  gf_gimage_free(g);
  gf_mesh_free(m);
}

typedef struct progress_log {
  int calls, monotonic;
  double last;
} progress_log;

static void note_progress(void *user, double fraction) {
  progress_log *log = user;
  log->monotonic = log->calls == 0 ? fraction > 0 : log->monotonic && fraction >= log->last;
  log->last = fraction;
  log->calls++;
}

static void test_deterministic(void) {
  gf_mesh *m = gimage_synth_sphere(24);
  gf_gimage *a = make(m, 65, 1, NULL), *b = make(m, 65, 2, NULL), *c = make(m, 65, 7, NULL);
  size_t bytes = 3 * 65 * 65 * sizeof(float);
  CHECK(memcmp(a->positions, b->positions, bytes) == 0);
  CHECK(memcmp(a->positions, c->positions, bytes) == 0);
  CHECK(memcmp(a->normals, c->normals, bytes) == 0);
  CHECK(a->source_hash == gf_gimage_source_hash(m) && a->source_hash != 0);
  gf_gimage_error_options eo = {0};
  gf_gimage_error_report s1, s2;
  gf_error err = {0};
  eo.threads = 1;
  CHECK_OK(gf_gimage_measure_error(a, m, &eo, &s1, &err), &err);
  eo.threads = 3;
  CHECK_OK(gf_gimage_measure_error(a, m, &eo, &s2, &err), &err);
  CHECK(memcmp(&s1, &s2, sizeof s1) == 0);
  /* threads = 0: every core (gf_parallel_workers), the same bytes */
  gf_gimage *d = make(m, 65, 0, NULL);
  CHECK(memcmp(a->positions, d->positions, bytes) == 0);
  CHECK(memcmp(a->normals, d->normals, bytes) == 0);
  eo.threads = 0;
  CHECK_OK(gf_gimage_measure_error(a, m, &eo, &s2, &err), &err);
  CHECK(memcmp(&s1, &s2, sizeof s1) == 0);
  /* One worker reports every item's progress, ending at exactly 1. */
  progress_log log = {0};
  eo.threads = 1;
  eo.progress = note_progress;
  eo.progress_user = &log;
  CHECK_OK(gf_gimage_measure_error(a, m, &eo, &s2, &err), &err);
  CHECK(memcmp(&s1, &s2, sizeof s1) == 0);
  CHECK(log.calls > 65 && log.monotonic && log.last == 1.0);
  gf_gimage_free(a), gf_gimage_free(b), gf_gimage_free(c), gf_gimage_free(d);
  gf_mesh_free(m);
}

static void test_error_falls(void) {
  gf_mesh *m = gimage_synth_torus(48, 0);
  double last = INFINITY, last_rms = INFINITY;
  uint32_t sizes[] = {7, 13, 25, 49};
  for (int i = 0; i < 4; i++) {
    gf_gimage *g = make(m, sizes[i], 0, NULL);
    gf_gimage_error_report st;
    gf_error err = {0};
    CHECK_OK(gf_gimage_measure_error(g, m, NULL, &st, &err), &err);
    printf("torus48 N=%u: hausdorff %.3g rms %.3g psnr %.1f normal %.2f deg\n", sizes[i],
           st.hausdorff, st.rms, st.psnr, st.normal_error_deg);
    CHECK(st.hausdorff < last);
    CHECK(st.rms < last_rms);
    CHECK(st.hausdorff >= st.rms);
    CHECK_NEAR(st.psnr, -20 * log10(st.rms), 1e-9);
    last = st.hausdorff, last_rms = st.rms;
    if (sizes[i] == 49) {
      /* N - 1 = 48: the image is the mesh itself, up to float rounding. */
      CHECK(st.hausdorff < 1e-6);
      CHECK(st.normal_error_deg < 1e-3);
    }
    gf_gimage_free(g);
  }
  gf_mesh_free(m);
  /* A plane resamples to itself at any N. */
  m = gimage_synth_disk(8);
  for (int k = 0; k < (int)m->vertex_count; k++)
    m->positions[3 * k + 2] = 0;
  gf_gimage *g = make(m, 21, 0, NULL);
  gf_gimage_error_report st;
  gf_error err = {0};
  CHECK_OK(gf_gimage_measure_error(g, m, NULL, &st, &err), &err);
  CHECK(st.hausdorff < 1e-7);
  gf_gimage_free(g);
  gf_mesh_free(m);
}

static void expect_error(const gf_mesh *m, uint32_t n, gf_status want, const char *needle) {
  gf_gimage_options o = {0};
  o.size = n;
  gf_gimage *g = (gf_gimage *)1;
  gf_error err = {0};
  gf_status s = gf_gimage_build(m, &o, &g, NULL, &err);
  CHECK_INT(s, want);
  CHECK(g == NULL);
  if (!strstr(err.message, needle))
    gf_test_fail(__FILE__, __LINE__, "message '%s' lacks '%s'", err.message, needle);
}

static void test_bad_input(void) {
  gf_mesh *m = gimage_synth_disk(6);
  expect_error(m, 100000, GF_ERR_LIMIT, "out of range");
  expect_error(m, 1, GF_ERR_LIMIT, "out of range");
  /* uv outside the square */
  double keep = m->uv[2 * 8];
  m->uv[2 * 8] = 1.5;
  expect_error(m, 17, GF_ERR_INVALID, "outside the unit square");
  m->uv[2 * 8] = NAN;
  expect_error(m, 17, GF_ERR_INVALID, "NaN");
  m->uv[2 * 8] = keep;
  m->positions[5] = INFINITY;
  expect_error(m, 17, GF_ERR_INVALID, "NaN or infinite positions");
  m->positions[5] = 0;
  /* flipped: swap two corners of one face */
  uint32_t t = m->faces[3 * 5 + 1];
  m->faces[3 * 5 + 1] = m->faces[3 * 5 + 2];
  m->faces[3 * 5 + 2] = t;
  expect_error(m, 17, GF_ERR_INVALID, "1 flipped uv triangles");
  m->faces[3 * 5 + 2] = m->faces[3 * 5 + 1];
  m->faces[3 * 5 + 1] = t;
  /* a face missing: a gap */
  m->face_count--;
  expect_error(m, 17, GF_ERR_INVALID, "leave gaps");
  m->face_count++;
  /* an index out of range */
  m->faces[7] = 1000;
  expect_error(m, 17, GF_ERR_INVALID, "names vertex 1000");
  gf_mesh_free(m);
  /* overlap: every face twice */
  m = gimage_synth_disk(3);
  gf_mesh *d = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_create(m->vertex_count, 2 * m->face_count, GF_MESH_UV, &d, &err), &err);
  memcpy(d->positions, m->positions, 3 * m->vertex_count * sizeof(double));
  memcpy(d->uv, m->uv, 2 * m->vertex_count * sizeof(double));
  memcpy(d->faces, m->faces, 3 * m->face_count * sizeof(uint32_t));
  memcpy(d->faces + 3 * m->face_count, m->faces, 3 * m->face_count * sizeof(uint32_t));
  expect_error(d, 9, GF_ERR_INVALID, "overlap");
  gf_mesh_free(d);
  /* no uv */
  free(m->uv);
  m->uv = NULL;
  expect_error(m, 9, GF_ERR_INVALID, "no uv");
  gf_mesh_free(m);
}

/* Colors: interpolated vertex colors, and a texture looked up through the
 * original mesh's own uv. */
static void test_colors(void) {
  gf_mesh *m = gimage_synth_disk(4);
  m->colors = malloc(3 * m->vertex_count * sizeof(float));
  for (size_t v = 0; v < m->vertex_count; v++)
    for (int k = 0; k < 3; k++)
      m->colors[3 * v + k] = (float)m->uv[2 * v] * (k + 1) / 3.0f;
  gf_gimage *g = make(m, 9, 0, NULL);
  CHECK(g->colors != NULL);
  CHECK_NEAR(g->colors[3 * (4 * 9 + 6) + 2], 6.0 / 8.0, 1e-6);
  gf_gimage_free(g);
  /* texture: a 2 x 1 picture, left half 0, right half 1 in red */
  float rgb[6] = {0, 0, 0, 1, 0.5f, 0.25f};
  gf_gimage_texture tex = {2, 1, rgb};
  gf_gimage_options o = {0};
  o.size = 9;
  o.omit = GF_MESH_COLOR;
  gf_error err = {0};
  CHECK_OK(gf_gimage_build(m, &o, &g, NULL, &err), &err);
  CHECK(g->colors == NULL);
  CHECK_OK(gf_gimage_apply_texture(g, m, &tex, 2, &err), &err);
  /* texel centres at u = 0.25 and 0.75, wrapping: u = 0.5 is halfway */
  CHECK_NEAR(g->colors[3 * (2 * 9 + 4)], 0.5, 1e-6);
  CHECK_NEAR(g->colors[3 * (2 * 9 + 6)], 1.0, 1e-6);
  CHECK_NEAR(g->colors[3 * (2 * 9 + 6) + 1], 0.5, 1e-6);
  gf_gimage *h = NULL;
  CHECK_OK(gf_gimage_build(m, &o, &h, NULL, &err), &err);
  CHECK_OK(gf_gimage_apply_texture(h, m, &tex, 0, &err), &err);
  CHECK(memcmp(g->colors, h->colors, 3 * 9 * 9 * sizeof(float)) == 0);
  gf_gimage_free(h);
  gf_gimage_free(g);
  gf_mesh_free(m);
}

static void test_to_mesh(void) {
  gf_mesh *m = gimage_synth_torus(8, 0);
  gf_gimage *g = make(m, 9, 0, NULL);
  gf_mesh *im = NULL;
  gf_error err = {0};
  CHECK_OK(gf_gimage_to_mesh(g, &im, &err), &err);
  CHECK_INT(im->vertex_count, 81);
  CHECK_INT(im->face_count, 2 * 64);
  /* quad (x, y) = (3, 2): triangles 2 * (2 * 8 + 3) and the next */
  size_t f = 2 * (2 * 8 + 3);
  CHECK_INT(im->faces[3 * f], 2 * 9 + 3);
  CHECK_INT(im->faces[3 * f + 1], 2 * 9 + 4);
  CHECK_INT(im->faces[3 * f + 2], 3 * 9 + 4);
  CHECK_INT(im->faces[3 * f + 5], 3 * 9 + 3);
  CHECK_NEAR(im->uv[2 * (3 * 9 + 4)], 0.5, 0);
  CHECK_NEAR(im->uv[2 * (3 * 9 + 4) + 1], 3.0 / 8, 0);
  gf_mesh_free(im);
  gf_gimage_free(g);
  gf_mesh_free(m);
}

/* formats/gimage.md §4.3: mated border pixels are joined into classes and
 * every pixel takes the values of the member with the LOWEST perimeter index
 * k. The two copies of a seam vertex get different colours here (the colour
 * of a vertex is its own uv), so before the copy each border pixel's colour
 * is its own uv, and after it the uv of its class's lowest member: the class
 * rule decides the value, and it is computed here from the spec alone
 * (k <-> C - k per segment, C = (s0 + t1)(N-1)), not from libgf. */
static long uf_find(long *parent, long k) {
  while (parent[k] != k)
    k = parent[k];
  return k;
}

static void border_uv(long k, long M, double uv[2]) {
  if (k < M)
    uv[0] = (double)k / M, uv[1] = 0;
  else if (k < 2 * M)
    uv[0] = 1, uv[1] = (double)(k - M) / M;
  else if (k < 3 * M)
    uv[0] = (double)(3 * M - k) / M, uv[1] = 1;
  else
    uv[0] = 0, uv[1] = (double)(4 * M - k) / M;
}

typedef struct seam_seg {
  double s0, s1, t1; /* copies [s0, s1] and [t0, t1] in sigma */
} seam_seg;

static void check_seam_classes(gf_mesh *m, uint32_t N, const seam_seg *segs, int nseg,
                               const char *what) {
  free(m->colors);
  m->colors = malloc(3 * m->vertex_count * sizeof(float));
  for (size_t v = 0; v < m->vertex_count; v++) {
    m->colors[3 * v] = (float)m->uv[2 * v];
    m->colors[3 * v + 1] = (float)m->uv[2 * v + 1];
    m->colors[3 * v + 2] = 0.25f;
  }
  gf_gimage_report rep;
  gf_gimage *g = make(m, N, 1, &rep);
  if (!g)
    return;
  CHECK(rep.seam_aligned);
  long M = N - 1, P = 4 * M;
  long *parent = malloc((size_t)P * sizeof *parent);
  for (long k = 0; k < P; k++)
    parent[k] = k;
  for (int i = 0; i < nseg; i++) {
    long C = lround((segs[i].s0 + segs[i].t1) * M);
    for (long k = lround(segs[i].s0 * M); k <= lround(segs[i].s1 * M); k++) {
      long a = uf_find(parent, ((k % P) + P) % P), b = uf_find(parent, (((C - k) % P) + P) % P);
      if (a != b)
        parent[a > b ? a : b] = a < b ? a : b; /* the root stays the lowest index */
    }
  }
  int wrong = 0, unequal = 0, highest_would_differ = 0;
  for (long k = 0; k < P; k++) {
    long r = uf_find(parent, k), hi = k;
    for (long q = 0; q < P; q++)
      if (uf_find(parent, q) == r && q > hi)
        hi = q;
    double uv[2], uvk[2], uvhi[2];
    border_uv(r, M, uv);
    border_uv(k, M, uvk);
    border_uv(hi, M, uvhi);
    size_t px = (size_t)lround(uvk[1] * M) * N + (size_t)lround(uvk[0] * M);
    size_t pr = (size_t)lround(uv[1] * M) * N + (size_t)lround(uv[0] * M);
    const float *c = g->colors + 3 * px;
    if (!(fabs(c[0] - uv[0]) <= 1e-6 && fabs(c[1] - uv[1]) <= 1e-6)) {
      if (wrong++ < 4)
        printf("%s: border pixel %ld has colour (%g, %g), expected (%g, %g) of pixel %ld\n", what,
               k, c[0], c[1], uv[0], uv[1], r);
    }
    if (fabs(uvhi[0] - uv[0]) + fabs(uvhi[1] - uv[1]) > 0.5 / M)
      highest_would_differ++;
    if (memcmp(g->positions + 3 * px, g->positions + 3 * pr, 12) ||
        memcmp(g->normals + 3 * px, g->normals + 3 * pr, 12) ||
        memcmp(g->colors + 3 * px, g->colors + 3 * pr, 12))
      unequal++;
  }
  CHECK_INT(wrong, 0);
  CHECK_INT(unequal, 0);
  CHECK(highest_would_differ >= P / 2); /* the rule matters on most of the border */
  /* The interior keeps its own values. */
  int inner = 0;
  for (uint32_t y = 1; y + 1 < N; y++)
    for (uint32_t x = 1; x + 1 < N; x++) {
      const float *c = g->colors + 3 * ((size_t)y * N + x);
      if (!(fabs(c[0] - (double)x / M) <= 1e-6 && fabs(c[1] - (double)y / M) <= 1e-6))
        inner++;
    }
  CHECK_INT(inner, 0);
  free(parent);
  gf_gimage_free(g);
}

static void test_seam_class_lowest(void) {
  /* Torus: bottom [0,1] ~ top [2,3], right [1,2] ~ left [3,4]; the four
   * corners are one class, whose lowest member is k = 0. */
  const seam_seg torus[2] = {{0, 1, 3}, {1, 2, 4}};
  gf_mesh *m = gimage_synth_torus(4, 0);
  check_seam_classes(m, 9, torus, 2, "torus 9");
  check_seam_classes(m, 13, torus, 2, "torus 13");
  gf_mesh_free(m);
  /* Octahedral sphere: each side folded at its middle, [a, a+1/2] ~
   * [a+1/2, a+1]; the four corners (the south pole) are one class. */
  const seam_seg sphere[4] = {{0, 0.5, 1}, {1, 1.5, 2}, {2, 2.5, 3}, {3, 3.5, 4}};
  m = gimage_synth_sphere(4);
  check_seam_classes(m, 9, sphere, 4, "sphere 9");
  gf_mesh_free(m);
}

int main(void) {
  test_vertices_exact();
  test_watertight();
  test_deterministic();
  test_error_falls();
  test_bad_input();
  test_colors();
  test_to_mesh();
  test_seam_class_lowest();
  return gf_test_finish("test_gimage");
}
