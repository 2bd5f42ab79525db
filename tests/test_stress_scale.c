/* Numerical stability under scale and offset (issue 8): the same mesh scaled
 * by s and translated by an offset goes through the whole chain in memory
 * (gf_param_build -> gf_gimage_build -> gf_field_build -> gf_tracer_trace)
 * and is compared with the chain of the untouched mesh, in object
 * coordinates (the images and fields store floats relative to a double
 * origin, the centre of the mesh's box). Where gf-param picks another map
 * for the transformed mesh (symmetric ties), the reference is the untouched
 * mesh through that run's own uv, so that every bound applies to every run:
 *   - uv: the largest difference of any output vertex's uv;
 *   - geometry image: the largest distance between a pixel and the scaled,
 *     translated reference pixel, as a fraction of the scaled diagonal;
 *   - field: entries whose hit/miss differs (fraction), and the largest uv
 *     difference where both hit;
 *   - lookups (refine): rays mapped by the same affine map give the same
 *     hit/miss, the same t (t is invariant under the map) and positions
 *     equal relative to the scale, with the tracer of the image and field
 *     in memory and with that of their default (16-bit) .gfp.
 * The mesh is built in memory in double; the file path is checked too: the
 * unit object at 1e7 written as OBJ (shortest round-trip decimals) and as
 * binary PLY (double properties) reads back bitwise, and its chain meets the
 * same bounds. The table printed is the measurement behind
 * formats/limits.md; the CHECKs assert the supported range stated there. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "gf/field.h"
#include "gf/gimage.h"
#include "gf/io.h"
#include "gf/mesh.h"
#include "gf/pack.h"
#include "gf/param.h"
#include "gf/trace.h"
#include "synthetic.h"
#include "test_support.h"

#define GIMAGE_N 33
#define FIELD_N 4
#define RAYS 300

typedef struct chain {
  gf_mesh *uv;
  uint32_t *src; /* gf_param_build's source_vertex of uv (NULL for a chain from given uv) */
  gf_gimage *g;
  gf_field *f;
  gf_tracer *tr;
  gf_tracer *ptr; /* through a default (quantized) .gfp */
  gf_param_report rep;
  double diag;
} chain;

typedef struct result {
  int ok; /* every stage succeeded */
  double uv_err, gimage_err, field_uv_err, field_mismatch;
  double field_pos_p50, field_pos_p99; /* surface points of both-hit entries, fraction of diag */
  double trace_mismatch, trace_t_err, trace_pos_err;
  double gfp_mismatch, gfp_pos_err; /* the same rays through the .gfp tracers */
  int nonfinite;                    /* a NaN or Inf left libgf */
} result;

static void chain_free(chain *c) {
  gf_tracer_free(c->ptr);
  gf_tracer_free(c->tr);
  gf_field_free(c->f);
  gf_gimage_free(c->g);
  gf_mesh_free(c->uv);
  gf_free(c->src);
  memset(c, 0, sizeof *c);
}

static double mesh_diag(const gf_mesh *m) {
  double lo[3], hi[3];
  gf_mesh_bounds(m, lo, hi);
  return sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
              (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

/* The chain after gf-param: from c->uv on. */
static int chain_rest(chain *c, gf_error *err) {
  gf_gimage_options go = {0};
  go.size = GIMAGE_N;
  go.threads = 1;
  if (gf_gimage_build(c->uv, &go, &c->g, NULL, err) != GF_OK)
    return 0;
  gf_field_options fo = {0};
  fo.n = FIELD_N;
  fo.threads = 1;
  if (gf_field_build(c->g, &fo, &c->f, NULL, err) != GF_OK)
    return 0;
  if (gf_tracer_create(c->g, c->f, &c->tr, err) != GF_OK)
    return 0;
  void *data = NULL;
  size_t size = 0;
  gf_pack *p = NULL;
  gf_status st = gf_pack_build(c->g, c->f, NULL, &data, &size, NULL, err);
  if (!st)
    st = gf_pack_read_memory(data, size, "stress.gfp", NULL, &p, err);
  if (!st)
    st = gf_tracer_from_pack(p, &c->ptr, err);
  gf_pack_free(p);
  gf_free(data);
  return st == GF_OK;
}

static int chain_run(const gf_mesh *m, chain *c, gf_error *err) {
  memset(c, 0, sizeof *c);
  c->diag = mesh_diag(m);
  gf_param_options po = {0};
  po.threads = 1;
  if (gf_param_build(m, &po, &c->uv, &c->src, &c->rep, err) != GF_OK)
    return 0;
  return chain_rest(c, err);
}

/* The reference for a run whose gf-param chose another map (symmetric ties):
 * the run's own uv mesh with the untouched mesh m's positions (each vertex
 * copies its input vertex bit for bit; one inserted at an edge's midpoint
 * is mapped back, (p - off) / s), through the rest of the chain. */
static int chain_own_uv(const gf_mesh *m, const chain *run, double s, const double off[3],
                        chain *c, gf_error *err) {
  memset(c, 0, sizeof *c);
  c->diag = mesh_diag(m);
  c->rep = run->rep;
  if (gf_mesh_clone(run->uv, &c->uv, err) != GF_OK)
    return 0;
  for (size_t v = 0; v < c->uv->vertex_count; v++)
    for (int k = 0; k < 3; k++)
      c->uv->positions[3 * v + k] = run->src[v] == UINT32_MAX
                                        ? (run->uv->positions[3 * v + k] - off[k]) / s
                                        : m->positions[3 * (size_t)run->src[v] + k];
  return chain_rest(c, err);
}

static gf_mesh *transformed(const gf_mesh *m, double s, const double off[3]) {
  gf_mesh *t = NULL;
  if (gf_mesh_clone(m, &t, NULL) != GF_OK)
    return NULL;
  for (size_t v = 0; v < t->vertex_count; v++)
    for (int k = 0; k < 3; k++)
      t->positions[3 * v + k] = m->positions[3 * v + k] * s + off[k];
  return t;
}

static double rnd(uint64_t *s) {
  *s = *s * 6364136223846793005ull + 1442695040888963407ull;
  return (double)(*s >> 11) / 9007199254740992.0;
}

static int finite_hit(const gf_trace_hit *h) {
  if (!h->hit)
    return 1;
  int ok = isfinite(h->t);
  for (int k = 0; k < 3; k++)
    ok = ok && isfinite(h->position[k]) && isfinite(h->normal[k]);
  return ok && isfinite(h->uv[0]) && isfinite(h->uv[1]);
}

/* The surface point of a geometry image at uv (gf/gimage.h's split), in
 * object coordinates. */
static void point_at(const gf_gimage *g, double u, double v, double p[3]) {
  uint32_t N = g->size;
  double x = u * (N - 1), y = v * (N - 1);
  uint32_t qx = x >= N - 1 ? N - 2 : (uint32_t)x, qy = y >= N - 1 ? N - 2 : (uint32_t)y;
  double fx = x - qx, fy = y - qy;
  const float *p00 = g->positions + 3 * ((size_t)qy * N + qx), *p10 = p00 + 3, *p01 = p00 + 3 * N,
              *p11 = p01 + 3;
  for (int k = 0; k < 3; k++) {
    if (fx >= fy) /* (p00, p10, p11) */
      p[k] = p00[k] + fx * ((double)p10[k] - p00[k]) + fy * ((double)p11[k] - p10[k]);
    else /* (p00, p11, p01) */
      p[k] = p00[k] + fy * ((double)p01[k] - p00[k]) + fx * ((double)p11[k] - p01[k]);
    p[k] += g->origin[k];
  }
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

static result compare(const chain *ref, const chain *c, double s, const double off[3]) {
  result r = {0};
  r.ok = 1;
  /* uv */
  if (ref->uv->vertex_count != c->uv->vertex_count) {
    r.uv_err = INFINITY;
  } else {
    for (size_t i = 0; i < 2 * c->uv->vertex_count; i++) {
      double d = fabs(ref->uv->uv[i] - c->uv->uv[i]);
      if (!isfinite(c->uv->uv[i]))
        r.nonfinite = 1;
      if (d > r.uv_err)
        r.uv_err = d;
    }
  }
  /* geometry image, relative to its size */
  size_t px = (size_t)GIMAGE_N * GIMAGE_N;
  for (size_t i = 0; i < px; i++) {
    double d2 = 0;
    for (int k = 0; k < 3; k++) {
      /* Object coordinates: the origin plus the local float. */
      double want = (ref->g->origin[k] + ref->g->positions[3 * i + k]) * s + off[k];
      double got = c->g->origin[k] + c->g->positions[3 * i + k];
      if (!isfinite(got))
        r.nonfinite = 1;
      d2 += (got - want) * (got - want);
    }
    double d = sqrt(d2) / (s * ref->diag);
    if (d > r.gimage_err)
      r.gimage_err = d;
  }
  /* field: hit/miss, uv, and the surface points of the hits (uv may differ
   * where both name one point: the two sides of a seam) */
  size_t S = ref->f->samples, mismatch = 0, entries = S * S, both = 0;
  double *pe = malloc(entries * sizeof *pe);
  for (size_t e = 0; e < entries; e++) {
    const float *a = &ref->f->uv[2 * e], *b = &c->f->uv[2 * e];
    if (!isfinite(b[0]) || !isfinite(b[1]))
      r.nonfinite = 1;
    int ha = a[0] >= 0, hb = b[0] >= 0;
    if (ha != hb) {
      mismatch++;
    } else if (ha) {
      double d = fmax(fabs((double)a[0] - b[0]), fabs((double)a[1] - b[1]));
      if (d > r.field_uv_err)
        r.field_uv_err = d;
      double pa[3], pb[3], d2 = 0;
      point_at(ref->g, a[0], a[1], pa);
      point_at(c->g, b[0], b[1], pb);
      for (int k = 0; k < 3; k++) {
        double back = (pb[k] - off[k]) / s;
        d2 += (back - pa[k]) * (back - pa[k]);
      }
      if (pe)
        pe[both] = sqrt(d2) / ref->diag;
      both++;
    }
  }
  if (pe && both) {
    qsort(pe, both, sizeof *pe, cmp_double);
    r.field_pos_p50 = pe[both / 2];
    r.field_pos_p99 = pe[(size_t)(0.99 * (double)(both - 1))];
  }
  free(pe);
  r.field_mismatch = (double)mismatch / (double)entries;
  /* lookups: chords of a ball around the reference object */
  gf_tracer_info info;
  gf_tracer_get_info(ref->tr, &info);
  double ctr[3], ext = 0;
  for (int k = 0; k < 3; k++) {
    ctr[k] = info.origin[k] + 0.5 * (info.box_min[k] + info.box_max[k]);
    ext = fmax(ext, info.box_max[k] - info.box_min[k]);
  }
  uint64_t rng = 7;
  size_t tm = 0, pm = 0;
  for (int i = 0; i < RAYS; i++) {
    gf_trace_ray a = {0}, b = {0};
    double tgt[3];
    for (int k = 0; k < 3; k++) {
      a.origin[k] = ctr[k] + ext * 2 * (rnd(&rng) - 0.5) * 3;
      tgt[k] = ctr[k] + ext * (rnd(&rng) - 0.5) * 0.8;
      a.direction[k] = tgt[k] - a.origin[k];
      b.origin[k] = a.origin[k] * s + off[k];
      b.direction[k] = a.direction[k] * s;
    }
    gf_trace_hit ha, hb, pa, pb;
    gf_tracer_trace(ref->tr, &a, GF_LOOKUP_REFINE, &ha);
    gf_tracer_trace(c->tr, &b, GF_LOOKUP_REFINE, &hb);
    gf_tracer_trace(ref->ptr, &a, GF_LOOKUP_REFINE, &pa);
    gf_tracer_trace(c->ptr, &b, GF_LOOKUP_REFINE, &pb);
    if (!finite_hit(&hb) || !finite_hit(&pb))
      r.nonfinite = 1;
    if (pa.hit != pb.hit) {
      pm++;
    } else if (pa.hit) {
      double d2 = 0;
      for (int k = 0; k < 3; k++) {
        double want = pa.position[k] * s + off[k];
        d2 += (pb.position[k] - want) * (pb.position[k] - want);
      }
      r.gfp_pos_err = fmax(r.gfp_pos_err, sqrt(d2) / (s * ref->diag));
    }
    if (ha.hit != hb.hit) {
      tm++;
      continue;
    }
    if (!ha.hit)
      continue;
    double dt = fabs(ha.t - hb.t), dp2 = 0;
    for (int k = 0; k < 3; k++) {
      double want = ha.position[k] * s + off[k];
      dp2 += (hb.position[k] - want) * (hb.position[k] - want);
    }
    r.trace_t_err = fmax(r.trace_t_err, dt);
    r.trace_pos_err = fmax(r.trace_pos_err, sqrt(dp2) / (s * ref->diag));
  }
  r.trace_mismatch = (double)tm / RAYS;
  r.gfp_mismatch = (double)pm / RAYS;
  return r;
}

/* The supported range (formats/limits.md): scale anywhere in [1e-6, 1e6],
 * |offset| <= 1e8 times the object's size. Geometry images, fields and .gfp
 * files keep float32 positions relative to a binary64 origin, so storing
 * costs 2^-24 of the size wherever the object lies; the input itself, a
 * binary64 mesh at R times its size from zero, is rounded by up to R * 2^-53
 * of its size per coordinate. q below is the sum of the two, with a factor 2
 * on the second for the differences the chain takes. */
typedef struct bounds {
  double gimage, field_mismatch, field_pos_p50, field_pos_p99, trace_mismatch, trace_t, trace_pos;
  double gfp_pos; /* plus the 16-bit position codes of the .gfp: one code is 2^-16 of a side */
} bounds;

static bounds supported_bounds(double offset_ratio) {
  bounds b;
  double q = 0x1p-24 + offset_ratio * 0x1p-52;
  b.gimage = 4 * q;
  /* Hit/miss flips: measured 0 in every run in range (each against its own
   * uv); allowed: 9 of the 9216 entries, 1 of the 300 rays. */
  b.field_mismatch = 0.001;
  b.trace_mismatch = 0.005;
  b.field_pos_p50 = 2 * q;
  b.field_pos_p99 = 16 * q;
  b.trace_t = 8 * q;
  b.trace_pos = 8 * q;
  b.gfp_pos = 8 * q + 0x1p-16;
  return b;
}

static void print_row(const char *mesh, double s, double off, double ratio, const result *r) {
  printf("%-7s %8.0e %8.0e R %7.1e | uv %8.2e | gimage %8.2e | field mism %6.4f pos p50 %8.2e "
         "p99 %8.2e | trace mism %5.3f t %8.2e pos %8.2e | gfp mism %5.3f pos %8.2e%s%s\n",
         mesh, s, off, ratio, r->uv_err, r->gimage_err, r->field_mismatch, r->field_pos_p50,
         r->field_pos_p99, r->trace_mismatch, r->trace_t_err, r->trace_pos_err, r->gfp_mismatch,
         r->gfp_pos_err, r->ok ? "" : "  FAILED", r->nonfinite ? "  NONFINITE" : "");
}

static int strict_uv; /* GF_STRESS_STRICT=1: uv must match on symmetric meshes too */
static size_t uv_changed;

/* One transformed run against the reference. assert_range: assert the
 * supported bounds; outside the range the row is a measurement, and only "a
 * clean status, no NaN" is asserted. exact: a power-of-two scale without
 * offset, which must give the same bits. uv_must_match: the mesh has no
 * symmetric ties (see formats/limits.md). */
/* The mesh through a file: written by gf_mesh_write (shortest round-trip
 * decimals in OBJ, binary64 properties in binary PLY) and read back, which
 * must give bitwise the positions written. */
static const char *via_file; /* NULL, or the path to go through */

static gf_mesh *through_file(gf_mesh *t, const char *path) {
  gf_error err = {0};
  gf_mesh_write_options wo = {0};
  wo.binary = 1; /* PLY; OBJ is text */
  gf_mesh *r = NULL;
  CHECK_OK(gf_mesh_write(path, t, &wo, &err), &err);
  CHECK_OK(gf_mesh_read(path, NULL, &r, &err), &err);
  if (r) {
    int same = r->vertex_count == t->vertex_count && r->face_count == t->face_count;
    size_t bad = 0;
    for (size_t i = 0; same && i < 3 * t->vertex_count; i++)
      bad += memcmp(&r->positions[i], &t->positions[i], sizeof(double)) != 0;
    CHECK(same);
    CHECK_INT(bad, 0);
  }
  gf_mesh_free(t);
  return r;
}

static void run_case(const char *name, const gf_mesh *m, const chain *ref, double s, double offset,
                     int assert_range, int exact, int uv_must_match) {
  double off[3] = {offset, -0.7 * offset, 0.3 * offset};
  gf_mesh *t = transformed(m, s, off);
  CHECK(t != NULL);
  if (t && via_file)
    t = through_file(t, via_file);
  if (!t)
    return;
  chain c;
  gf_error err = {0};
  int ok = chain_run(t, &c, &err);
  result r = {0};
  if (ok) {
    r = compare(ref, &c, s, off);
  } else {
    r.ok = 0;
    printf("  (%s at scale %g offset %g: %s)\n", name, s, offset, err.message);
    /* The only failures allowed, beyond the range: positions that coincide
     * once rounded (faces of zero area, an image without extent). */
    CHECK(!assert_range);
    CHECK(strstr(err.message, "coincide") != NULL || strstr(err.message, "extent") != NULL ||
          strstr(err.message, "zero area") != NULL);
  }
  print_row(via_file ? strrchr(via_file, '.') + 1 : name, s, offset, fabs(offset) / (s * ref->diag),
            &r);
  CHECK(!r.nonfinite);
  if (!ok || !assert_range) {
    chain_free(&c); /* also what a failed chain_run made */
    gf_mesh_free(t);
    return;
  }
  int same_uv = r.uv_err <= 1e-6;
  if (uv_must_match || exact || strict_uv)
    CHECK_NEAR(r.uv_err, 0, 1e-6);
  chain own = {0};
  if (!same_uv) {
    /* Another map resamples the surface elsewhere: measure against the
     * untouched mesh through the run's own uv, so that every bound below
     * applies to this run as well. */
    uv_changed++;
    int own_ok = chain_own_uv(m, &c, s, off, &own, &err);
    CHECK(own_ok);
    if (!own_ok) {
      printf("  (%s: the own-uv reference failed: %s)\n", name, err.message);
      chain_free(&own);
      chain_free(&c);
      gf_mesh_free(t);
      return;
    }
    r = compare(&own, &c, s, off);
    print_row("  own uv", s, offset, fabs(offset) / (s * ref->diag), &r);
    CHECK(!r.nonfinite);
    ref = &own;
  }
  bounds b = supported_bounds(fabs(offset) / (s * ref->diag));
  if (exact) {
    /* Scales by powers of two without offset are exact in binary floating
     * point: the whole chain must give the same bits. */
    CHECK_NEAR(r.gimage_err, 0, 0);
    for (int k = 0; k < 3; k++) { /* the origin, (min + max) / 2, and the box scale exactly */
      CHECK(c.g->origin[k] == ref->g->origin[k] * s && c.f->origin[k] == c.g->origin[k]);
      CHECK(c.f->box_min[k] == (float)(ref->f->box_min[k] * s));
      CHECK(c.f->box_max[k] == (float)(ref->f->box_max[k] * s));
    }
    CHECK_NEAR(r.field_mismatch, 0, 0);
    CHECK_NEAR(r.field_uv_err, 0, 0);
    CHECK_NEAR(r.trace_mismatch, 0, 0);
    CHECK_NEAR(r.trace_t_err, 0, 0);
    CHECK_NEAR(r.gfp_mismatch, 0, 0);
    CHECK_NEAR(r.gfp_pos_err, 0, 0);
  }
  CHECK_NEAR(r.field_mismatch, 0, b.field_mismatch);
  CHECK_NEAR(r.trace_mismatch, 0, b.trace_mismatch);
  CHECK_NEAR(r.gfp_mismatch, 0, b.trace_mismatch);
  CHECK_NEAR(r.gimage_err, 0, b.gimage);
  CHECK_NEAR(r.field_pos_p50, 0, b.field_pos_p50);
  CHECK_NEAR(r.field_pos_p99, 0, b.field_pos_p99);
  CHECK_NEAR(r.trace_t_err, 0, b.trace_t);
  CHECK_NEAR(r.trace_pos_err, 0, b.trace_pos);
  CHECK_NEAR(r.gfp_pos_err, 0, b.gfp_pos);
  if (s == 1 && offset == 1e7 && !via_file) {
    /* gf_gimage_measure_error compares the image (origin + floats) with the
     * mesh in object coordinates: the same fractions of the diagonal as at
     * the origin. */
    gf_gimage_error_options eo = {0};
    eo.threads = 1;
    gf_gimage_error_report ea, eb;
    gf_error e2 = {0};
    CHECK_OK(gf_gimage_measure_error(ref->g, ref->uv, &eo, &ea, &e2), &e2);
    CHECK_OK(gf_gimage_measure_error(c.g, c.uv, &eo, &eb, &e2), &e2);
    CHECK_NEAR(eb.hausdorff, ea.hausdorff, 4 * b.gimage);
    CHECK_NEAR(eb.rms, ea.rms, 4 * b.gimage);
  }
  chain_free(&own);
  chain_free(&c);
  gf_mesh_free(t);
}

static void test_mesh(const char *name, gf_mesh *m, int full, int uvm) {
  CHECK(m != NULL);
  if (!m)
    return;
  chain ref;
  gf_error err = {0};
  int ok = chain_run(m, &ref, &err);
  CHECK(ok);
  if (!ok) {
    printf("%s: reference chain failed: %s\n", name, err.message);
    chain_free(&ref);
    gf_mesh_free(m);
    return;
  }
  printf("%s: %zu faces, diagonal %.4g, method %s\n", name, m->face_count, ref.diag,
         gf_param_method_name(ref.rep.method_used));
  /* Exact: powers of two. */
  run_case(name, m, &ref, 0x1p-20, 0, 1, 1, uvm);
  run_case(name, m, &ref, 0x1p20, 0, 1, 1, uvm);
  /* Decimal scales: the mesh's own doubles are rounded once. */
  run_case(name, m, &ref, 1e-6, 0, 1, 0, uvm);
  run_case(name, m, &ref, 1e6, 0, 1, 0, uvm);
  if (full) {
    run_case(name, m, &ref, 1e-3, 0, 1, 0, uvm);
    run_case(name, m, &ref, 1e3, 0, 1, 0, uvm);
  }
  /* Offsets: up to 1e8 object sizes supported, at any scale. */
  double d = ref.diag;
  run_case(name, m, &ref, 1, 10 * d, 1, 0, uvm);
  run_case(name, m, &ref, 1e6, 1e3 * 1e6 * d, 1, 0, uvm);
  run_case(name, m, &ref, 1e-6, 1e3 * 1e-6 * d, 1, 0, uvm);
  run_case(name, m, &ref, 1, 1e7, 1, 0, uvm); /* the unit object at 1e7 */
  run_case(name, m, &ref, 1e6, 1e8 * 1e6 * d, 1, 0, uvm);
  run_case(name, m, &ref, 1e-6, 1e8 * 1e-6 * d, 1, 0, uvm);
  if (full) {
    run_case(name, m, &ref, 1, 1e5 * d, 1, 0, uvm);
    run_case(name, m, &ref, 1e6, 1e7, 1, 0, uvm); /* 1e7 absolute: 10 sizes at this scale */
  } else {
    /* The file path (a real mesh only: it has no ties). */
    via_file = "test_stress_scale.scratch/far.obj";
    run_case(name, m, &ref, 1, 1e7, 1, 0, uvm);
    via_file = "test_stress_scale.scratch/far.ply";
    run_case(name, m, &ref, 1, 1e7, 1, 0, uvm);
    via_file = NULL;
  }
  {
    /* Beyond the range: measured, printed, no NaN, a clean status. Double
     * input itself rounds by R * 2^-53 of the size. */
    run_case(name, m, &ref, 1e-3, 1e7, 0, 0, uvm); /* R ~ 4e9 */
    run_case(name, m, &ref, 1, 1e10 * d, 0, 0, uvm);
    run_case(name, m, &ref, 1e-6, 1e7, 0, 0, uvm); /* R ~ 4e12 */
    run_case(name, m, &ref, 1, 1e15 * d, 0, 0, uvm);
  }
  chain_free(&ref);
  gf_mesh_free(m);
}

int main(void) {
  printf("mesh       scale   offset R (offset / diagonal) | max errors: uv (uv units), positions "
         "(fractions of the "
         "diagonal), t (ray units)\n");
  strict_uv = getenv("GF_STRESS_STRICT") && atoi(getenv("GF_STRESS_STRICT"));
  mkdir("test_stress_scale.scratch", 0755);
  test_mesh("sphere", gf_synth_sphere(3), 1, 0);
  test_mesh("torus", gf_synth_torus(1.0, 0.4, 32, 16), 1, 0);
  const char *path = gf_test_path(GF_TEST_DATA, "genus-bob.obj");
  gf_mesh *bob = NULL;
  gf_error err = {0};
  CHECK_OK(gf_mesh_read(path, NULL, &bob, &err), &err);
  if (bob)
    test_mesh("bob", bob, 0, 1);
  printf("runs in range whose uv changed (symmetric ties in gf-param; measured against their own "
         "uv): %zu\n",
         uv_changed);
  return gf_test_finish("test_stress_scale");
}
