/* The geometry field's definition and build (gf/field.h): the box, the
 * sample order, the BVH build equal to the brute-force reference bit for bit,
 * the same bits for any thread count and for bands, hits where the analytic
 * surface says so, and the errors. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "bvh_internal.h" /* bvh_stream_set_width: both kernels are checked */
#include "gf/field.h"
#include "test_field_util.h"
#include "test_support.h"

static gf_field *build(const gf_gimage *g, uint32_t n, int threads, gf_field_method method,
                       uint32_t rb, uint32_t re, gf_field_report *st) {
  gf_field_options o = {0};
  o.n = n;
  o.threads = threads;
  o.method = method;
  o.row_begin = rb;
  o.row_end = re;
  gf_field *f = NULL;
  gf_error err = {0};
  CHECK_OK(gf_field_build(g, &o, &f, st, &err), &err);
  return f;
}

static int same_table(const gf_field *a, const gf_field *b) {
  if (!a || !b || a->row_begin != b->row_begin || a->row_end != b->row_end)
    return 0;
  return memcmp(a->uv, b->uv, gf_field_table_bytes(a->n, a->row_end - a->row_begin)) == 0;
}

static void test_box_and_samples(void) {
  gf_gimage *g = fu_torus(17, 1.0, 0.25);
  float lo[3], hi[3];
  gf_error err = {0};
  CHECK_OK(gf_field_box(g, lo, hi, &err), &err);
  double ext = 0;
  for (int k = 0; k < 3; k++)
    ext = fmax(ext, g->bbox_max[k] - g->bbox_min[k]);
  for (int k = 0; k < 3; k++) {
    /* Padded by 1% of the largest extent, rounded outward to float. */
    CHECK((double)lo[k] <= g->bbox_min[k] - GF_FIELD_MARGIN * ext);
    CHECK((double)hi[k] >= g->bbox_max[k] + GF_FIELD_MARGIN * ext);
    CHECK_NEAR(lo[k], g->bbox_min[k] - 0.01 * ext, 1e-6);
    CHECK_NEAR(hi[k], g->bbox_max[k] + 0.01 * ext, 1e-6);
  }
  /* Sample order: faces -X +X -Y +Y -Z +Z, n x n each, (c, r) along the two
   * other axes in x, y, z order, index face n^2 + r n + c. */
  const uint32_t n = 3;
  const int axes[6][3] = {{0, 1, 2}, {0, 1, 2}, {1, 0, 2}, {1, 0, 2}, {2, 0, 1}, {2, 0, 1}};
  for (uint32_t face = 0; face < 6; face++)
    for (uint32_t r = 0; r < n; r++)
      for (uint32_t c = 0; c < n; c++) {
        float p[3];
        gf_field_sample_position(n, lo, hi, face * n * n + r * n + c, p);
        int a = axes[face][0], b0 = axes[face][1], b1 = axes[face][2];
        CHECK(p[a] == ((face & 1) ? hi[a] : lo[a]));
        CHECK(p[b0] == (float)(lo[b0] + (c + 0.5) / n * ((double)hi[b0] - lo[b0])));
        CHECK(p[b1] == (float)(lo[b1] + (r + 0.5) / n * ((double)hi[b1] - lo[b1])));
      }
  CHECK_INT(gf_field_table_bytes(32, 0), 6144ull * 6144 * 8);
  CHECK_INT(gf_field_table_bytes(24, 10), 10ull * 3456 * 8);
  gf_gimage_free(g);
}

/* The BVH build equals the brute-force reference bit for bit, with the
 * widest kernel this processor runs and with the portable 4-lane one. */
static void test_brute_force(const char *name, gf_gimage *g, uint32_t n) {
  gf_field_report sb, sr;
  gf_field *a = build(g, n, 2, GF_FIELD_BVH, 0, 0, &sb);
  gf_field *b = build(g, n, 2, GF_FIELD_BRUTE_FORCE, 0, 0, &sr);
  bvh_stream_set_width(4);
  gf_field *c = build(g, n, 2, GF_FIELD_BVH, 0, 0, NULL);
  bvh_stream_set_width(0);
  int same = same_table(a, b);
  CHECK(same);
  CHECK(same_table(c, b));
  gf_field_free(c);
  if (!same)
    fprintf(stderr, "%s, n = %u: BVH and brute force differ\n", name, n);
  CHECK_INT(sb.hits, sr.hits);
  CHECK(sb.hits > 0);
  const uint64_t S = 6ull * n * n;
  CHECK_INT(sb.entries, S * S);
  CHECK_INT(sb.same_face, S * n * n);
  CHECK_INT(sb.traced + sb.culled + sb.same_face, sb.entries);
  /* Same-face pairs are misses. */
  int same_face_miss = 1;
  for (uint32_t i = 0; i < S && a; i++)
    for (uint32_t j = i / (n * n) * n * n; j < (i / (n * n) + 1) * n * n; j++)
      if (gf_field_entry(a, i, j)[0] != -1.0f || gf_field_entry(a, i, j)[1] != -1.0f)
        same_face_miss = 0;
  CHECK(same_face_miss);
  gf_field_free(a);
  gf_field_free(b);
}

static void test_threads_and_bands(void) {
  gf_gimage *g = fu_sphere(33, 0.2);
  const uint32_t n = 5, S = 6 * n * n;
  gf_field *one = build(g, n, 1, GF_FIELD_BVH, 0, 0, NULL);
  const int counts[] = {2, 3, 7};
  for (int k = 0; k < 3; k++) {
    gf_field *f = build(g, n, counts[k], GF_FIELD_BVH, 0, 0, NULL);
    CHECK(same_table(one, f));
    gf_field_free(f);
  }
  const uint32_t cuts[][2] = {{0, 1}, {7, 61}, {S - 3, S}, {0, S}};
  for (int k = 0; k < 4; k++) {
    gf_field *band = build(g, n, 2, GF_FIELD_BVH, cuts[k][0], cuts[k][1], NULL);
    CHECK(band && band->row_begin == cuts[k][0] && band->row_end == cuts[k][1]);
    if (band)
      CHECK(memcmp(band->uv, gf_field_entry(one, cuts[k][0], 0),
                   gf_field_table_bytes(n, cuts[k][1] - cuts[k][0])) == 0);
    gf_field_free(band);
  }
  gf_field_free(one);
  gf_gimage_free(g);
}

static double dot3(const double *a, const double *b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Against the analytic unit sphere: a segment whose line passes well inside
 * the sphere hits, one that stays well outside misses, and the hit's uv maps
 * to a point near the segment's first crossing of the sphere. */
static void test_analytic_sphere(void) {
  gf_gimage *g = fu_sphere(65, 0);
  const uint32_t n = 6, S = 6 * n * n, nn = n * n;
  gf_field *f = build(g, n, 2, GF_FIELD_BVH, 0, 0, NULL);
  size_t wrong_hit = 0, wrong_miss = 0, far = 0, checked = 0, asym = 0, pairs = 0;
  for (uint32_t i = 0; f && i < S; i++) {
    float pi[3];
    gf_field_sample_position(n, f->box_min, f->box_max, i, pi);
    for (uint32_t j = 0; j < S; j++) {
      if (i / nn == j / nn)
        continue;
      float pj[3];
      gf_field_sample_position(n, f->box_min, f->box_max, j, pj);
      double o[3] = {pi[0], pi[1], pi[2]}, d[3] = {pj[0] - o[0], pj[1] - o[1], pj[2] - o[2]};
      /* Distance of the segment's line from the centre, and its first
       * crossing of the unit sphere. */
      double dd = dot3(d, d), od = dot3(o, d), oo = dot3(o, o);
      double tc = -od / dd, dist2 = oo - od * od / dd;
      const float *e = gf_field_entry(f, i, j);
      int hit = e[0] != -1.0f;
      if (tc > 0 && tc < 1 && dist2 < 0.95 * 0.95) {
        if (!hit)
          wrong_miss++;
        double t = tc - sqrt((1 - dist2) / dd);
        if (hit) {
          double p[3], q[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
          fu_point_at_uv(g, e[0], e[1], p);
          double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
          if (sqrt(dx * dx + dy * dy + dz * dz) > 0.02)
            far++;
          checked++;
        }
      }
      if (dist2 > 1.0 && hit)
        wrong_hit++;
      if (i < j) {
        pairs++;
        asym += hit != (gf_field_entry(f, j, i)[0] != -1.0f);
      }
    }
  }
  CHECK_INT(wrong_miss, 0);
  CHECK_INT(wrong_hit, 0);
  CHECK_INT(far, 0);
  CHECK(checked > 10000);
  /* A segment crosses a closed surface from both ends or from neither. */
  CHECK(asym * 1000 < pairs);
  gf_field_free(f);
  gf_gimage_free(g);
}

static void test_errors(void) {
  gf_gimage *g = fu_sphere(9, 0);
  gf_field_options o = {0};
  gf_field *f = (gf_field *)1;
  gf_error err = {0};
  o.n = 1;
  CHECK_STATUS(gf_field_build(g, &o, &f, NULL, &err), GF_ERR_ARGUMENT);
  CHECK(f == NULL);
  CHECK(strstr(err.message, "[2, 128]") != NULL);
  o.n = GF_FIELD_MAX_N + 1;
  CHECK_STATUS(gf_field_build(g, &o, &f, NULL, &err), GF_ERR_ARGUMENT);
  CHECK(strstr(err.message, "129") != NULL && strstr(err.message, "128") != NULL);
  o.n = 4;
  o.row_begin = 10;
  o.row_end = 5;
  CHECK_STATUS(gf_field_build(g, &o, &f, NULL, &err), GF_ERR_ARGUMENT);
  o.row_begin = 0;
  o.row_end = 6 * 16 + 1;
  CHECK_STATUS(gf_field_build(g, &o, &f, NULL, &err), GF_ERR_ARGUMENT);
  /* Too big for the limit: refused before allocating, pointing to bands. */
  o.row_end = 0;
  o.n = 64;
  o.max_bytes = (size_t)1 << 20;
  CHECK_STATUS(gf_field_build(g, &o, &f, NULL, &err), GF_ERR_LIMIT);
  CHECK(strstr(err.message, "--rows") != NULL && strstr(err.message, "MB") != NULL);
  CHECK(gf_field_build_bytes(64, 0, 9) > gf_field_table_bytes(64, 0));
  o.max_bytes = 0;
  o.n = 4;
  g->positions[5] = NAN;
  CHECK_STATUS(gf_field_build(g, &o, &f, NULL, &err), GF_ERR_INVALID);
  for (size_t i = 0; i < 3 * 81; i++)
    g->positions[i] = 0.5f;
  CHECK_STATUS(gf_field_build(g, &o, &f, NULL, &err), GF_ERR_INVALID);
  gf_gimage_free(g);
}

int main(void) {
  fprintf(stderr, "test_field: stream kernel of %d lanes\n", bvh_stream_width());
  test_box_and_samples();
  gf_gimage *sphere = fu_sphere(17, 0.3), *torus = fu_torus(21, 1.0, 0.35);
  gf_gimage *latlong = fu_latlong(19), *odd = fu_sphere(12, 0.1);
  test_brute_force("bumpy sphere", sphere, 3);
  test_brute_force("bumpy sphere", sphere, 5);
  test_brute_force("torus", torus, 4);
  test_brute_force("lat-long sphere", latlong, 4);
  test_brute_force("sphere of 12 x 12 (partial blocks)", odd, 4);
  gf_gimage_free(sphere);
  gf_gimage_free(torus);
  gf_gimage_free(latlong);
  gf_gimage_free(odd);
  test_threads_and_bands();
  test_analytic_sphere();
  test_errors();
  return gf_test_finish("test_field");
}
