/* The runtime lookup: exact entries at sample pairs, refine against brute
 * force on the image's mesh and against the analytic sphere and torus,
 * origins inside the box, never a hit behind the origin. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/pack.h"
#include "gf/trace.h"
#include "test_support.h"
#include "test_trace_util.h"

static double dist3(const double a[3], const double b[3]) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

static gf_tracer *tracer_of(const gf_gimage *g, const gf_field *f, int quantized, unsigned omit) {
  gf_error err = {0};
  gf_tracer *tr = NULL;
  if (!quantized && !omit) {
    CHECK_OK(gf_tracer_create(g, f, &tr, &err), &err);
    return tr;
  }
  gf_pack_options opt = {0};
  opt.lossless = !quantized;
  opt.omit = omit;
  void *data;
  size_t size;
  gf_pack *p = NULL;
  CHECK_OK(gf_pack_build(g, f, &opt, &data, &size, NULL, &err), &err);
  CHECK_OK(gf_pack_read_memory(data, size, "t.gfp", NULL, &p, &err), &err);
  if (p)
    CHECK_OK(gf_tracer_from_pack(p, &tr, &err), &err);
  gf_pack_free(p);
  gf_free(data);
  return tr;
}

/* A ray through two random points on the box's surface. */
static void random_chord(const gf_field *f, uint64_t *rng, double o[3], double d[3]) {
  double a[3], b[3];
  for (int pass = 0; pass < 2; pass++) {
    double *p = pass ? b : a;
    int face = (int)(tu_rand(rng) * 6), k = face / 2;
    for (int m = 0; m < 3; m++)
      p[m] = f->box_min[m] + tu_rand(rng) * ((double)f->box_max[m] - f->box_min[m]);
    p[k] = face & 1 ? f->box_max[k] : f->box_min[k];
  }
  for (int m = 0; m < 3; m++) {
    d[m] = b[m] - a[m];
    o[m] = a[m] - 0.5 * d[m]; /* from outside the box */
  }
}

/* The surface point at uv on an N x N image's triangles, written from
 * gimage.md (quad (x, y) split along p00-p11), not from libgf's helper. */
static void spec_surface(const float *pos, uint32_t N, double u, double v, double out[3]) {
  double px = u * (N - 1), py = v * (N - 1);
  long x = (long)floor(px), y = (long)floor(py);
  x = x < 0 ? 0 : x > (long)N - 2 ? (long)N - 2 : x;
  y = y < 0 ? 0 : y > (long)N - 2 ? (long)N - 2 : y;
  double fx = px - x, fy = py - y;
  const float *p00 = pos + 3 * ((size_t)y * N + x), *p10 = p00 + 3, *p01 = p00 + 3 * (size_t)N,
              *p11 = p01 + 3;
  for (int k = 0; k < 3; k++)
    out[k] = fx >= fy ? p00[k] + fx * ((double)p10[k] - p00[k]) + fy * ((double)p11[k] - p10[k])
                      : p00[k] + fx * ((double)p11[k] - p01[k]) + fy * ((double)p01[k] - p00[k]);
}

/* Entry (i, j) comes back exactly for a ray along the chord i -> j. The
 * quantized expectations are formats/gfp.md's formulas written out here
 * (uv16: q = round(u 65534), decoded q / 65534; unorm16 positions: q =
 * round(65535 (p - lo) / (hi - lo)), decoded lo + (hi - lo) q / 65535), never
 * libgf's own encoders, so that a changed constant fails. */
static void test_sample_pairs(void) {
  gf_gimage *g = tu_sphere_gimage(9);
  gf_field *f = tu_field_alloc(g, 3);
  uint64_t rng = 11;
  uint32_t S = f->samples, nn = 9, N = g->size;
  for (size_t e = 0; e < (size_t)S * S; e++)
    if (e / S / nn != e % S / nn && tu_rand(&rng) < 0.7) {
      f->uv[2 * e] = (float)tu_rand(&rng);
      f->uv[2 * e + 1] = (float)tu_rand(&rng);
    }
  /* The positions a uv16/unorm16 file decodes to, by the spec. */
  float *qpos = malloc((size_t)N * N * 3 * sizeof(float));
  CHECK(qpos != NULL);
  for (size_t i = 0; i < (size_t)N * N * 3; i++) {
    int k = (int)(i % 3);
    double lo = f->box_min[k], hi = f->box_max[k];
    double q = floor(65535.0 * (g->positions[i] - lo) / (hi - lo) + 0.5);
    q = q < 0 ? 0 : q > 65535 ? 65535 : q;
    qpos[i] = (float)(lo + (hi - lo) * (q / 65535.0));
  }
  for (int quantized = 0; quantized <= 1; quantized++) {
    gf_tracer *tr = tracer_of(g, f, quantized, 0);
    if (!tr)
      continue;
    size_t wrong[2] = {0, 0}, hits = 0;
    double worst = 0;
    for (uint32_t i = 0; i < S; i++)
      for (uint32_t j = 0; j < S; j++) {
        if (i / nn == j / nn)
          continue;
        double a[3], b[3];
        CHECK(gf_tracer_sample_position(tr, i, a));
        gf_tracer_sample_position(tr, j, b);
        gf_trace_ray ray = {{0}, {0}, -1e300, 0};
        for (int k = 0; k < 3; k++) {
          ray.direction[k] = b[k] - a[k];
          ray.origin[k] = a[k] - 0.25 * ray.direction[k];
        }
        const float *stored = &f->uv[2 * ((size_t)i * S + j)];
        double su = stored[0], sv = stored[1];
        if (quantized && su >= 0) {
          su = (float)(floor(su * 65534.0 + 0.5) / 65534.0);
          sv = (float)(floor(sv * 65534.0 + 0.5) / 65534.0);
        }
        double expect[3] = {0, 0, 0};
        if (su >= 0)
          spec_surface(quantized ? qpos : g->positions, N, su, sv, expect);
        hits += su >= 0;
        for (int mode = 0; mode < 2; mode++) {
          gf_trace_hit h;
          int hit = gf_tracer_trace(tr, &ray, (gf_lookup)mode, &h);
          int ok = hit == (su >= 0);
          if (ok && hit) {
            double d = dist3(h.position, expect);
            worst = d > worst ? d : worst;
            ok = h.entry == i && h.exit == j && h.uv[0] == su && h.uv[1] == sv && d <= 1e-9 &&
                 !h.reverse;
          }
          if (!ok)
            wrong[mode]++;
        }
      }
    /* Measured: worst 0 (the same double arithmetic on the same floats). */
    CHECK(hits > 1000);
    CHECK_INT(wrong[0], 0);
    CHECK_INT(wrong[1], 0);
    gf_tracer_free(tr);
  }
  free(qpos);
  tu_field_free(f);
  gf_gimage_free(g);
}

/* On a brute-force field: refine finds the mesh's own first hit. */
static void test_refine_vs_brute(void) {
  gf_gimage *g = tu_sphere_gimage(17);
  gf_field *f = tu_field_alloc(g, 4);
  tu_field_brute(f, g);
  for (int quantized = 0; quantized <= 1; quantized++) {
    gf_tracer *tr = tracer_of(g, f, quantized, quantized ? GF_MESH_NORMAL : 0);
    if (!tr)
      continue;
    gf_tracer_info info;
    gf_tracer_get_info(tr, &info);
    CHECK_INT(info.quantized_field, quantized);
    CHECK_INT(info.has_normals, !quantized);
    uint64_t rng = 5;
    int rays = 3000, agree = 0, both = 0, exact = 0, near_ok = 0, near_hits = 0;
    for (int r = 0; r < rays; r++) {
      gf_trace_ray ray = {{0}, {0}, 0, 0};
      random_chord(f, &rng, ray.origin, ray.direction);
      double t, uv[2];
      int ref = tu_mesh_hit(g, ray.origin, ray.direction, 0, &t, uv);
      gf_trace_hit h;
      int hit = gf_tracer_trace(tr, &ray, GF_LOOKUP_REFINE, &h);
      agree += hit == ref;
      if (hit && ref) {
        both++;
        double p[3];
        for (int k = 0; k < 3; k++)
          p[k] = ray.origin[k] + t * ray.direction[k];
        /* Quantized positions move the surface by up to 1e-5 of the box. */
        double tol = quantized ? 1e-4 * info.diagonal : 1e-9 * info.diagonal;
        exact += dist3(p, h.position) <= tol;
        double nl =
            sqrt(h.normal[0] * h.normal[0] + h.normal[1] * h.normal[1] + h.normal[2] * h.normal[2]);
        double cosn = (h.normal[0] * p[0] + h.normal[1] * p[1] + h.normal[2] * p[2]) /
                      sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        CHECK_NEAR(nl, 1, 1e-6);
        /* Without normals, the triangle's: coarse at N = 17. */
        CHECK(cosn > (quantized ? 0.8 : 0.99));
      }
      gf_trace_hit hn;
      if (gf_tracer_trace(tr, &ray, GF_LOOKUP_NEAREST, &hn) && ref) {
        near_hits++;
        /* Within a cell of the field of the surface. */
        double rr = sqrt(hn.position[0] * hn.position[0] + hn.position[1] * hn.position[1] +
                         hn.position[2] * hn.position[2]);
        near_ok += fabs(rr - 1) < 0.05;
      }
    }
    printf("brute n=4 N=17 %s: agree %d/%d, exact %d/%d\n", quantized ? "quantized" : "float",
           agree, rays, exact, both);
    CHECK(agree >= rays * 0.99);
    CHECK(both > rays / 4);
    CHECK(exact >= both * (quantized ? 0.98 : 0.995));
    CHECK(near_ok == near_hits);
    gf_tracer_free(tr);
  }
  tu_field_free(f);
  gf_gimage_free(g);
}

/* The sphere with bumps: each position scaled by 1 + a sin 5x sin 5y sin 5z,
 * computed from the float position, so that mated border pixels stay
 * bitwise equal. Concave between the bumps: rays cross it several times. */
static gf_gimage *bumpy_gimage(uint32_t N, double a) {
  gf_gimage *g = tu_sphere_gimage(N);
  if (!g)
    return NULL;
  for (size_t i = 0; i < (size_t)N * N; i++) {
    float *p = g->positions + 3 * i;
    double s = 1 + a * sin(5.0 * p[0]) * sin(5.0 * p[1]) * sin(5.0 * p[2]);
    for (int k = 0; k < 3; k++)
      p[k] = (float)(p[k] * s);
  }
  gf_gimage_update_bounds(g);
  return g;
}

typedef struct first_tally {
  int rays, hits, missed, phantom, later;
  double t_err; /* largest |t - first t|, of the diagonal */
} first_tally;

/* Refine (and only refine) against tu_mesh_hit_exact, the mesh's first hit. */
static void first_check(const gf_tracer *tr, const gf_gimage *g, const double o[3],
                        const double d[3], double tmin, double diag, first_tally *ft) {
  gf_trace_ray ray = {{o[0], o[1], o[2]}, {d[0], d[1], d[2]}, tmin, 0};
  gf_trace_hit h;
  int hit = gf_tracer_trace(tr, &ray, GF_LOOKUP_REFINE, &h);
  double t;
  uint32_t tri;
  int ref = tu_mesh_hit_exact(g, o, d, tmin, &t, &tri);
  ft->rays++;
  if (hit && !ref) {
    ft->phantom++;
    return;
  }
  if (!hit) {
    ft->missed += ref;
    return;
  }
  ft->hits++;
  double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  double e = fabs(h.t - t) * len / diag;
  if (e > ft->t_err)
    ft->t_err = e;
  if (e > 1e-9 && ft->later++ < 3)
    printf("  not the first hit: t %.17g, first %.17g (triangle %u): o %.17g %.17g %.17g d %.17g "
           "%.17g %.17g\n",
           h.t, t, tri, o[0], o[1], o[2], d[0], d[1], d[2]);
}

/* Every refine hit is the mesh's first hit (gf/trace.h), on convex,
 * non-convex and genus-1 images, for rays of every kind: random, along the
 * axes (through the box's centre and the octahedral sphere's fold points),
 * from sample to sample, aimed exactly at pixels (vertices of the mesh,
 * border pixels included, where the walk crosses the cut), and from the
 * surface inwards (origins inside the box). A walk's window can hold a
 * later crossing than the first (a grazing ray's exit, the crossing behind a
 * fold vertex): that is what this catches. Misses where the mesh is hit are
 * refine's documented blind spot (features between chords) and bounded. */
static void test_refine_first_hit(void) {
  struct {
    const char *name;
    gf_gimage *g;
    uint32_t n;
  } cases[4] = {{"sphere N=17 n=6", tu_sphere_gimage(17), 6},
                {"sphere N=33 n=8", tu_sphere_gimage(33), 8},
                {"torus N=33 n=8", tu_torus_gimage(33, 1, 0.35), 8},
                {"bumpy N=33 n=8", bumpy_gimage(33, 0.2), 8}};
  const char *fam[5] = {"random", "axis", "samples", "pixels", "inside"};
  for (int c = 0; c < 4; c++) {
    gf_gimage *g = cases[c].g;
    gf_field *f = NULL;
    gf_tracer *tr = NULL;
    gf_error err = {0};
    if (g)
      CHECK_OK(tu_tracer_build(g, cases[c].n, &f, &tr, &err), &err);
    if (!tr) {
      gf_gimage_free(g);
      continue;
    }
    gf_tracer_info info;
    gf_tracer_get_info(tr, &info);
    double diag = info.diagonal, lo[3], ext[3];
    for (int k = 0; k < 3; k++) {
      lo[k] = info.origin[k] + info.box_min[k];
      ext[k] = info.box_max[k] - info.box_min[k];
    }
    uint32_t N = g->size;
    uint64_t rng = 11 + (uint64_t)c;
    first_tally ft[5];
    memset(ft, 0, sizeof ft);
    for (int q = 0; q < 500; q++) {
      double u[3], ul = 0, tg[3], o[3], d[3];
      for (int k = 0; k < 3; k++) {
        u[k] = tu_rand(&rng) - 0.5;
        ul += u[k] * u[k];
        tg[k] = lo[k] + ext[k] * tu_rand(&rng);
      }
      ul = sqrt(ul);
      for (int k = 0; k < 3; k++) {
        o[k] = tg[k] + 2 * diag * u[k] / ul;
        d[k] = tg[k] - o[k];
      }
      first_check(tr, g, o, d, 0, diag, &ft[0]);
    }
    /* A 15 x 15 grid from each side: row 7 is the box's centre plane. */
    for (int side = 0; side < 6; side++)
      for (int i = 0; i < 15; i++)
        for (int j = 0; j < 15; j++) {
          int k = side / 2, a = (k + 1) % 3, b = (k + 2) % 3;
          double o[3], d[3] = {0, 0, 0};
          o[a] = lo[a] + ext[a] * i / 14.0;
          o[b] = lo[b] + ext[b] * j / 14.0;
          o[k] = side & 1 ? lo[k] + ext[k] + diag : lo[k] - diag;
          d[k] = side & 1 ? -1 : 1;
          first_check(tr, g, o, d, 0, diag, &ft[1]);
        }
    for (int q = 0; q < 500; q++) {
      uint32_t i = (uint32_t)(tu_rand(&rng) * info.samples),
               j = (uint32_t)(tu_rand(&rng) * info.samples);
      double a[3], b[3], o[3], d[3];
      gf_tracer_sample_position(tr, i, a);
      gf_tracer_sample_position(tr, j, b);
      for (int k = 0; k < 3; k++) {
        d[k] = b[k] - a[k];
        o[k] = q & 1 ? a[k] - 3 * d[k] : a[k];
      }
      if (d[0] != 0 || d[1] != 0 || d[2] != 0)
        first_check(tr, g, o, d, 0, diag, &ft[2]);
    }
    /* At pixels, a quarter of them on the border; every third along an axis. */
    for (int q = 0; q < 600; q++) {
      uint32_t x = (uint32_t)(tu_rand(&rng) * N), y = (uint32_t)(tu_rand(&rng) * N);
      if (q % 4 == 0)
        x = q % 8 == 0 ? 0 : N - 1;
      double u[3], ul = 0, o[3], d[3];
      for (int k = 0; k < 3; k++) {
        u[k] = tu_rand(&rng) - 0.5;
        ul += u[k] * u[k];
      }
      if (q % 3 == 0) {
        u[0] = u[1] = u[2] = 0;
        u[q / 3 % 3] = q & 1 ? 1 : -1;
        ul = 1;
      }
      ul = sqrt(ul);
      for (int k = 0; k < 3; k++) {
        double p = info.origin[k] + g->positions[3 * ((size_t)y * N + x) + k];
        o[k] = p + 2 * diag * u[k] / ul;
        d[k] = -u[k] / ul;
      }
      first_check(tr, g, o, d, 0, diag, &ft[3]);
    }
    /* From a pixel into the object, tmin a hair: the next crossing. */
    for (int q = 0; q < 500; q++) {
      uint32_t x = (uint32_t)(tu_rand(&rng) * N), y = (uint32_t)(tu_rand(&rng) * N);
      double o[3], d[3];
      for (int k = 0; k < 3; k++) {
        o[k] = info.origin[k] + g->positions[3 * ((size_t)y * N + x) + k];
        d[k] = -o[k] + 0.6 * (tu_rand(&rng) - 0.5);
      }
      first_check(tr, g, o, d, 1e-9 * diag, diag, &ft[4]);
    }
    for (int q = 0; q < 5; q++) {
      printf("refine first hit, %s, %-7s: rays %d, hits %d (all first: %d later), max |dt| %.1e "
             "of the diagonal; missed %d, phantom %d\n",
             cases[c].name, fam[q], ft[q].rays, ft[q].hits, ft[q].later, ft[q].t_err, ft[q].missed,
             ft[q].phantom);
      CHECK_INT(ft[q].phantom, 0);
      CHECK_INT(ft[q].later, 0);
      CHECK(ft[q].t_err <= 1e-9);
      CHECK(ft[q].hits > ft[q].rays / 4);
      CHECK(ft[q].missed * 50 <= ft[q].rays); /* <= 2 % */
    }
    gf_tracer_free(tr);
    gf_field_free(f);
    gf_gimage_free(g);
  }
}

static int same_point(const float *a, const float *b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2]; /* +0 == -0 */
}

/* gf_gimage_border_mates (gf/gimage.h): the copies of each cut point form
 * one cycle, in ascending perimeter order. The octahedral sphere's border
 * folds about each side's midpoint (4 midpoints alone, 28 pairs, the 4
 * corners one point); the torus's opposite sides are copies (corners again
 * one point). */
static void test_border_mates(void) {
  gf_gimage *imgs[2] = {tu_sphere_gimage(17), tu_torus_gimage(9, 1, 0.35)};
  int want[2][3] = {{4, 28, 1}, {0, 14, 1}}; /* cycles of length 1, 2, 4 */
  for (int c = 0; c < 2; c++) {
    gf_gimage *g = imgs[c];
    if (!g)
      continue;
    uint32_t N = g->size, m = N - 1, M = 4 * m;
    int32_t *mate = malloc(M * sizeof *mate);
    gf_error err = {0};
    CHECK_OK(gf_gimage_border_mates(N, g->positions, mate, &err), &err);
    uint32_t px[4 * 16 + 4][2];
    for (uint32_t k = 0; k < M; k++) {
      uint32_t s = k % m, side = k / m;
      px[k][0] = side == 0 ? s : side == 1 ? m : side == 2 ? m - s : 0;
      px[k][1] = side == 0 ? 0 : side == 1 ? s : side == 2 ? m : m - s;
    }
    int cycles[5] = {0};
    for (uint32_t k = 0; k < M; k++) {
      CHECK(mate[k] >= 0 && (uint32_t)mate[k] < M);
      if (!(mate[k] >= 0 && (uint32_t)mate[k] < M))
        break;
      /* The cycle through k: all copies of k's point, and only those. */
      int len = 0, ascending_breaks = 0;
      uint32_t j = k;
      do {
        uint32_t next = (uint32_t)mate[j];
        ascending_breaks += next <= j;
        j = next;
        len++;
      } while (j != k && len <= (int)M);
      CHECK(j == k);
      CHECK_INT(ascending_breaks, 1);
      int copies = 0;
      const float *pk = g->positions + 3 * ((size_t)px[k][1] * N + px[k][0]);
      for (uint32_t l = 0; l < M; l++)
        copies += same_point(pk, g->positions + 3 * ((size_t)px[l][1] * N + px[l][0]));
      CHECK_INT(copies, len);
      if (len == 1 || len == 2 || len == 4) {
        /* Count each cycle once, at its smallest index. */
        uint32_t lo = k;
        for (uint32_t i = (uint32_t)mate[k]; i != k; i = (uint32_t)mate[i])
          lo = i < lo ? i : lo;
        cycles[len] += lo == k;
      }
    }
    CHECK_INT(cycles[1], want[c][0]);
    CHECK_INT(cycles[2], want[c][1]);
    CHECK_INT(cycles[4], want[c][2]);
    printf("border mates N=%u: %d alone, %d pairs, %d of four\n", N, cycles[1], cycles[2],
           cycles[4]);
    CHECK(gf_gimage_border_mates(1, g->positions, mate, &err) == GF_ERR_ARGUMENT);
    CHECK(gf_gimage_border_mates(N, NULL, mate, &err) == GF_ERR_ARGUMENT);
    free(mate);
    gf_gimage_free(g);
  }
}

/* Refine converges to the analytic surface: within 1e-5 of the diagonal at
 * a fine image, and the error falls about 4x per doubling of N (the
 * triangles' sagitta). */
static void refine_analytic(int torus, const uint32_t *sizes, int count, double *worst_out,
                            double *agree_out) {
  const double R = 1.0, r = 0.4;
  for (int s = 0; s < count; s++) {
    gf_gimage *g = torus ? tu_torus_gimage(sizes[s], R, r) : tu_sphere_gimage(sizes[s]);
    gf_field *f = tu_field_alloc(g, 6);
    if (torus)
      tu_field_torus(f, R, r);
    else
      tu_field_sphere(f);
    gf_tracer *tr = tracer_of(g, f, 0, 0);
    gf_tracer_info info;
    gf_tracer_get_info(tr, &info);
    uint64_t rng = 99;
    int rays = 600, counted = 0, agree = 0;
    double worst = 0;
    for (int k = 0; k < rays; k++) {
      gf_trace_ray ray = {{0}, {0}, 0, 0};
      random_chord(f, &rng, ray.origin, ray.direction);
      double t;
      int ref = torus ? tu_torus_hit(R, r, ray.origin, ray.direction, 0, 2, &t)
                      : tu_sphere_hit(ray.origin, ray.direction, 0, &t);
      double p[3], nrm[3], len = 0, dl = 0;
      if (ref) {
        for (int m = 0; m < 3; m++)
          p[m] = ray.origin[m] + t * ray.direction[m];
        if (torus) {
          double rho = sqrt(p[0] * p[0] + p[1] * p[1]);
          nrm[0] = p[0] - R * p[0] / rho;
          nrm[1] = p[1] - R * p[1] / rho;
          nrm[2] = p[2];
        } else {
          memcpy(nrm, p, sizeof nrm);
        }
        for (int m = 0; m < 3; m++) {
          len += nrm[m] * nrm[m];
          dl += ray.direction[m] * ray.direction[m];
        }
      }
      double cosang = ref ? fabs(nrm[0] * ray.direction[0] + nrm[1] * ray.direction[1] +
                                 nrm[2] * ray.direction[2]) /
                                sqrt(len * dl)
                          : 1;
      if (cosang < 0.2)
        continue; /* grazing: the hit moves along the ray */
      gf_trace_hit h;
      int hit = gf_tracer_trace(tr, &ray, GF_LOOKUP_REFINE, &h);
      counted++;
      agree += hit == ref;
      if (hit && ref) {
        double e = dist3(h.position, p) / info.diagonal;
        if (e > worst)
          worst = e;
      }
    }
    worst_out[s] = worst;
    agree_out[s] = (double)agree / counted;
    gf_tracer_free(tr);
    tu_field_free(f);
    gf_gimage_free(g);
  }
}

static void test_refine_analytic(void) {
  const uint32_t sizes[3] = {257, 513, 1025};
  double worst[3], agree[3];
  refine_analytic(0, sizes, 3, worst, agree);
  printf("sphere: worst refine error / diagonal at N = 257, 513, 1025: %.3g %.3g %.3g; "
         "agreement %.4f %.4f %.4f\n",
         worst[0], worst[1], worst[2], agree[0], agree[1], agree[2]);
  CHECK(worst[2] <= 1e-5);
  CHECK(worst[1] < worst[0] / 2.5 && worst[2] < worst[1] / 2.5);
  for (int s = 0; s < 3; s++)
    CHECK(agree[s] >= 0.995);
  const uint32_t tsizes[2] = {513, 1025};
  refine_analytic(1, tsizes, 2, worst, agree);
  printf("torus: worst refine error / diagonal at N = 513, 1025: %.3g %.3g; agreement %.4f "
         "%.4f\n",
         worst[0], worst[1], agree[0], agree[1]);
  CHECK(worst[1] <= 1e-5);
  CHECK(worst[1] < worst[0] / 2.5);
  for (int s = 0; s < 2; s++)
    CHECK(agree[s] >= 0.995);
}

/* Origins inside the box, and no hit behind the origin ever. */
static void test_inside_and_behind(void) {
  gf_gimage *g = tu_sphere_gimage(33);
  gf_field *f = tu_field_alloc(g, 4);
  tu_field_sphere(f);
  gf_tracer *tr = tracer_of(g, f, 1, 0);
  uint64_t rng = 3;
  double cell = 2.02 / 4 * sqrt(3.0);
  for (int k = 0; k < 500; k++) {
    double d[3] = {tu_rand(&rng) - 0.5, tu_rand(&rng) - 0.5, tu_rand(&rng) - 0.5};
    /* From the centre: the line's first hit lies behind, the last ahead. */
    gf_trace_ray ray = {{0, 0, 0}, {d[0], d[1], d[2]}, 0, 0};
    for (int mode = 0; mode < 3; mode++) {
      gf_trace_hit h;
      int hit = gf_tracer_trace(tr, &ray, (gf_lookup)mode, &h);
      CHECK(hit);
      if (!hit)
        continue;
      double rr = sqrt(h.position[0] * h.position[0] + h.position[1] * h.position[1] +
                       h.position[2] * h.position[2]);
      CHECK_NEAR(rr, 1, mode == GF_LOOKUP_REFINE ? 1e-2 : 0.1);
      CHECK(h.t > 0);
      if (mode != GF_LOOKUP_REFINE)
        CHECK(h.reverse);
    }
    /* From the surface outwards: nothing ahead (tmin above the lookup's
     * error for nearest and linear, a hair for refine). */
    double len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    gf_trace_ray out = {{d[0] / len, d[1] / len, d[2] / len}, {d[0], d[1], d[2]}, 0, 0};
    for (int mode = 0; mode < 3; mode++) {
      gf_trace_hit h;
      out.tmin = (mode == GF_LOOKUP_REFINE ? 1e-3 : cell) / len;
      CHECK(!gf_tracer_trace(tr, &out, (gf_lookup)mode, &h));
    }
    /* From just beyond the sphere, pointing away: a miss. */
    gf_trace_ray away = {
        {1.005 * d[0] / len, 1.005 * d[1] / len, 1.005 * d[2] / len}, {d[0], d[1], d[2]}, 0, 0};
    gf_trace_hit h;
    CHECK(!gf_tracer_trace(tr, &away, GF_LOOKUP_REFINE, &h));
  }
  /* Random origins and directions anywhere: hits only ahead, within tmax. */
  size_t behind = 0, hits = 0;
  for (int k = 0; k < 3000; k++) {
    gf_trace_ray ray;
    for (int m = 0; m < 3; m++) {
      ray.origin[m] = 3 * (tu_rand(&rng) - 0.5);
      ray.direction[m] = tu_rand(&rng) - 0.5;
    }
    ray.tmin = tu_rand(&rng) * 0.5;
    ray.tmax = k % 2 ? 0 : 1 + 3 * tu_rand(&rng);
    for (int mode = 0; mode < 3; mode++) {
      gf_trace_hit h;
      if (!gf_tracer_trace(tr, &ray, (gf_lookup)mode, &h))
        continue;
      hits++;
      if (!(h.t > ray.tmin) || (ray.tmax > 0 && h.t > ray.tmax))
        behind++;
      if (mode == GF_LOOKUP_REFINE) {
        double p[3];
        for (int m = 0; m < 3; m++)
          p[m] = ray.origin[m] + h.t * ray.direction[m];
        CHECK(dist3(p, h.position) < 1e-12);
      }
    }
  }
  CHECK(hits > 1000);
  CHECK_INT(behind, 0);
  /* Degenerate rays miss. */
  gf_trace_hit h;
  gf_trace_ray zero = {{0, 0, 5}, {0, 0, 0}, 0, 0};
  CHECK(!gf_tracer_trace(tr, &zero, GF_LOOKUP_REFINE, &h));
  gf_trace_ray nan = {{NAN, 0, 5}, {0, 0, -1}, 0, 0};
  CHECK(!gf_tracer_trace(tr, &nan, GF_LOOKUP_NEAREST, &h));
  gf_trace_ray inf = {{0, 0, 5}, {0, INFINITY, -1}, 0, 0};
  CHECK(!gf_tracer_trace(tr, &inf, GF_LOOKUP_LINEAR, &h));
  gf_trace_ray down = {{0, 0, 5}, {0, 0, -1}, 0, 0};
  CHECK(gf_tracer_trace(tr, &down, GF_LOOKUP_REFINE, &h));
  CHECK_NEAR(h.t, 4, 1e-3);
  CHECK_NEAR(h.position[2], 1, 1e-3);
  down.tmax = 3.9;
  CHECK(!gf_tracer_trace(tr, &down, GF_LOOKUP_REFINE, &h));
  CHECK(!gf_tracer_trace(tr, &down, GF_LOOKUP_NEAREST, &h));
  gf_tracer_free(tr);
  tu_field_free(f);
  gf_gimage_free(g);
}

static void test_names(void) {
  gf_lookup m = GF_LOOKUP_NEAREST;
  CHECK(gf_lookup_from_name("refine", &m) && m == GF_LOOKUP_REFINE);
  CHECK(gf_lookup_from_name("linear", &m) && m == GF_LOOKUP_LINEAR);
  CHECK(!gf_lookup_from_name("cubic", &m) && m == GF_LOOKUP_LINEAR);
  CHECK(strcmp(gf_lookup_name(GF_LOOKUP_NEAREST), "nearest") == 0);
}

int main(void) {
  test_names();
  test_sample_pairs();
  test_refine_vs_brute();
  test_refine_first_hit();
  test_border_mates();
  test_inside_and_behind();
  test_refine_analytic();
  return gf_test_finish("test_trace");
}
