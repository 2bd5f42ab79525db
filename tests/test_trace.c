/* The runtime lookup: exact entries at sample pairs, refine against brute
 * force on the image's mesh and against the analytic sphere and torus,
 * origins inside the box, never a hit behind the origin. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/pack.h"
#include "gf/trace.h"
#include "pack_internal.h"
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
  CHECK_OK(gf_pack_encode(g, f, &opt, &data, &size, NULL, &err), &err);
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

/* Entry (i, j) comes back exactly for a ray along the chord i -> j. */
static void test_sample_pairs(void) {
  gf_gimage *g = tu_sphere_gimage(9);
  gf_field *f = tu_field_alloc(g, 3);
  uint64_t rng = 11;
  uint32_t S = f->samples, nn = 9;
  for (size_t e = 0; e < (size_t)S * S; e++)
    if (e / S / nn != e % S / nn && tu_rand(&rng) < 0.7) {
      f->uv[2 * e] = (float)tu_rand(&rng);
      f->uv[2 * e + 1] = (float)tu_rand(&rng);
    }
  for (int quantized = 0; quantized <= 1; quantized++) {
    gf_tracer *tr = tracer_of(g, f, quantized, 0);
    if (!tr)
      continue;
    size_t wrong[2] = {0, 0}, hits = 0;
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
        float su = stored[0], sv = stored[1];
        if (quantized && su >= 0) {
          uint16_t q[2];
          gfq_uv_encode(su, sv, q);
          gfq_uv_decode(q, &su, &sv);
        }
        double expect[3] = {0, 0, 0};
        if (su >= 0)
          gfp_gimage_eval(g->positions, g->size, su, sv, expect);
        hits += su >= 0;
        for (int mode = 0; mode < 2; mode++) {
          gf_trace_hit h;
          int hit = gf_tracer_trace(tr, &ray, (gf_lookup)mode, &h);
          int ok = hit == (su >= 0);
          if (ok && hit)
            ok = h.entry == i && h.exit == j && h.uv[0] == su && h.uv[1] == sv &&
                 dist3(h.position, expect) <= (quantized ? 5e-5 : 1e-9) && !h.reverse;
          if (!ok)
            wrong[mode]++;
        }
      }
    CHECK(hits > 1000);
    CHECK_INT(wrong[0], 0);
    CHECK_INT(wrong[1], 0);
    gf_tracer_free(tr);
  }
  tu_field_free(f);
  gf_gimage_free(g);
}

/* On a brute-force field: refine finds the mesh's own first hit. */
static void test_refine_vs_brute(void) {
  gf_gimage *g = tu_sphere_gimage(17);
  gf_field *f = tu_field_alloc(g, 4);
  tu_field_brute(f, g);
  for (int quantized = 0; quantized <= 1; quantized++) {
    gf_tracer *tr = tracer_of(g, f, quantized, quantized ? GF_PACK_OMIT_NORMALS : 0);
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
  test_inside_and_behind();
  test_refine_analytic();
  return gf_test_finish("test_trace");
}
