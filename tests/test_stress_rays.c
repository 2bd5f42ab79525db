/* Rays at the edge of exactness (issue 8), for the BVH (gf/bvh.h) and the
 * runtime lookup (gf/trace.h): grazing rays along faces, rays along the
 * cube's edges and through its corners, rays aimed exactly at vertices and
 * edge midpoints, rays with zero (and negative zero) direction components,
 * origins on the surface, tiny and huge distances and direction lengths,
 * invalid rays. Every BVH query is compared with brute force (the same
 * watertight test on every triangle: bit for bit) and, where the answer is
 * known in closed form, with it; every refine query with the first hit of
 * the watertight test in double on every triangle of the geometry image's
 * mesh (refine's contract, gf/trace.h). No NaN may leave libgf. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/bvh.h"
#include "gf/field.h"
#include "gf/trace.h"
#include "synthetic.h"
#include "test_support.h"
#include "test_trace_util.h"

/* ---- BVH ----------------------------------------------------------------- */

typedef struct scene {
  gf_mesh *mesh;
  float *pos;
  gf_bvh *bvh;
} scene;

static int scene_make(gf_mesh *m, scene *s) {
  s->mesh = m;
  s->pos = malloc(12 * m->vertex_count);
  for (size_t i = 0; i < 3 * m->vertex_count; i++)
    s->pos[i] = (float)m->positions[i];
  gf_error err = {0};
  s->bvh = NULL;
  CHECK_OK(gf_bvh_build_mesh(m, NULL, &s->bvh, &err), &err);
  return s->bvh != NULL;
}

static void scene_free(scene *s) {
  gf_bvh_free(s->bvh);
  free(s->pos);
  gf_mesh_free(s->mesh);
}

/* Every triangle, smallest t, ties to the lowest index (gf/bvh.h). */
static int brute(const scene *s, const gf_ray *r, gf_hit *h) {
  h->triangle = GF_BVH_MISS;
  for (size_t f = 0; f < s->mesh->face_count; f++) {
    const uint32_t *t = s->mesh->faces + 3 * f;
    float tt, u, v;
    if (gf_ray_triangle(r, s->pos + 3 * t[0], s->pos + 3 * t[1], s->pos + 3 * t[2], &tt, &u, &v) &&
        (h->triangle == GF_BVH_MISS || tt < h->t)) {
      h->triangle = (uint32_t)f;
      h->t = tt;
      h->u = u;
      h->v = v;
    }
  }
  return h->triangle != GF_BVH_MISS;
}

static size_t bvh_queries, bvh_disagree, bvh_nonfinite;

/* BVH against brute force, bit for bit; returns the BVH's hit. */
static int cast(const scene *s, const gf_ray *r, gf_hit *h) {
  gf_hit b;
  int hit = gf_bvh_intersect(s->bvh, r, h);
  int bh = brute(s, r, &b);
  bvh_queries++;
  if (hit != bh || (hit && (h->triangle != b.triangle || memcmp(&h->t, &b.t, 4) != 0 ||
                            memcmp(&h->u, &b.u, 4) != 0 || memcmp(&h->v, &b.v, 4) != 0))) {
    if (bvh_disagree++ < 5)
      printf("bvh/brute disagree: o %.9g %.9g %.9g d %.9g %.9g %.9g: %d tri %u t %.9g vs %d tri %u "
             "t %.9g\n",
             r->org[0], r->org[1], r->org[2], r->dir[0], r->dir[1], r->dir[2], hit, h->triangle,
             h->t, bh, b.triangle, b.t);
  }
  if (hit && !(isfinite(h->t) && isfinite(h->u) && isfinite(h->v)))
    bvh_nonfinite++;
  if (gf_bvh_occluded(s->bvh, r) != bh)
    bvh_disagree++;
  return hit;
}

static gf_ray ray(double ox, double oy, double oz, double dx, double dy, double dz) {
  gf_ray r;
  r.org[0] = (float)ox;
  r.org[1] = (float)oy;
  r.org[2] = (float)oz;
  r.dir[0] = (float)dx;
  r.dir[1] = (float)dy;
  r.dir[2] = (float)dz;
  r.tmin = 0;
  r.tmax = INFINITY;
  return r;
}

static void hit_point(const gf_ray *r, const gf_hit *h, double p[3]) {
  for (int k = 0; k < 3; k++)
    p[k] = r->org[k] + (double)h->t * r->dir[k];
}

static double dist(const double a[3], const double b[3]) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

static void test_cube(void) {
  scene s;
  if (!scene_make(gf_synth_cube(4), &s))
    return;
  gf_hit h;
  size_t missed = 0, wrong_t = 0, n = 0;
  /* Grazing: in the plane of the top face z = 1, along x, at every y on a
   * grid that includes the vertex lines (multiples of 0.5) and the cube's
   * edges y = +-1. The top face is edge-on (no hit); the ray enters the -X
   * face at its top edge, t = 2 exactly. */
  for (int i = -8; i <= 8; i++) {
    double y = i / 8.0;
    gf_ray r = ray(-3, y, 1, 1, 0, 0);
    n++;
    if (!cast(&s, &r, &h))
      missed++;
    else if (h.t != 2.0f)
      wrong_t++;
    /* Tilted by one part in 1e7 into the cube: it must still hit at t = 2
     * within the tilt. */
    r = ray(-3, y, 1, 1, 0, -1e-7);
    n++;
    if (!cast(&s, &r, &h))
      missed++;
    else if (fabs(h.t - 2.0) > 1e-5)
      wrong_t++;
  }
  /* Just outside the edge y = 1: no triangle. */
  gf_ray out = ray(-3, nextafterf(1.0f, 2.0f), 1, 1, 0, 0);
  CHECK(!cast(&s, &out, &h));
  out = ray(-3, 0.5, nextafterf(1.0f, 2.0f), 1, 0, 0);
  CHECK(!cast(&s, &out, &h));
  printf("cube grazing/edge rays: %zu, missed %zu, wrong t %zu\n", n, missed, wrong_t);
  CHECK_INT(missed, 0);
  CHECK_INT(wrong_t, 0);
  /* Along the cube's 12 edges (from outside, along the edge's line): the
   * first hit is the edge's first corner. */
  missed = wrong_t = 0;
  for (int axis = 0; axis < 3; axis++)
    for (int a = -1; a <= 1; a += 2)
      for (int b = -1; b <= 1; b += 2) {
        double o[3], d[3] = {0, 0, 0}, c[3];
        int k1 = (axis + 1) % 3, k2 = (axis + 2) % 3;
        o[axis] = -4;
        o[k1] = a;
        o[k2] = b;
        d[axis] = 1;
        memcpy(c, o, sizeof c);
        c[axis] = -1;
        gf_ray r = ray(o[0], o[1], o[2], d[0], d[1], d[2]);
        double p[3];
        if (!cast(&s, &r, &h))
          missed++;
        else if (hit_point(&r, &h, p), dist(p, c) > 0)
          wrong_t++;
      }
  /* Through the 8 corners, from outside along each corner's diagonal and
   * along off-diagonal directions that still leave the cube behind. */
  for (int c = 0; c < 8; c++) {
    double v[3] = {c & 1 ? 1 : -1, c & 2 ? 1 : -1, c & 4 ? 1 : -1};
    for (int q = 0; q < 4; q++) {
      double w[3] = {v[0] * (1 + 0.3 * (q == 1)), v[1] * (1 + 0.7 * (q == 2)),
                     v[2] * (1 + 0.2 * (q == 3))};
      gf_ray r = ray(v[0] + 3 * w[0], v[1] + 3 * w[1], v[2] + 3 * w[2], -w[0], -w[1], -w[2]);
      double p[3];
      if (!cast(&s, &r, &h))
        missed++;
      else if (hit_point(&r, &h, p), dist(p, v) > 1e-6)
        wrong_t++;
    }
  }
  printf("cube edges and corners: missed %zu, off the corner %zu\n", missed, wrong_t);
  CHECK_INT(missed, 0);
  CHECK_INT(wrong_t, 0);
  /* Zero direction components (and -0.0): straight down onto the top face
   * at vertex lines and inside faces, t exact. */
  missed = wrong_t = 0;
  for (int i = -4; i <= 4; i++)
    for (int j = -4; j <= 4; j++) {
      double x = i / 4.0, y = j / 4.0;
      if (fabs(x) == 1 || fabs(y) == 1)
        continue; /* the cube's edges: covered above */
      gf_ray r = ray(x, y, 5, 0, 0, -1);
      if (i & 1)
        r.dir[0] = -0.0f;
      if (j & 1)
        r.dir[1] = -0.0f;
      if (!cast(&s, &r, &h))
        missed++;
      else if (h.t != 4.0f)
        wrong_t++;
      /* Origin on the top face: the face itself is at t = 0, excluded by
       * tmin = 0; the bottom face is hit at t = 2. Upwards: nothing. */
      r = ray(x, y, 1, 0, 0, -1);
      if (!cast(&s, &r, &h))
        missed++;
      else if (h.t != 2.0f)
        wrong_t++;
      r = ray(x, y, 1, 0, 0, 1);
      if (cast(&s, &r, &h))
        wrong_t++;
    }
  printf("cube axis rays: missed %zu, wrong %zu\n", missed, wrong_t);
  CHECK_INT(missed, 0);
  CHECK_INT(wrong_t, 0);
  /* Distances: 1e6 away with |d| = 1, 1e-20 and 1e20. */
  double lens[3] = {1, 1e-20, 1e20};
  for (int q = 0; q < 3; q++) {
    gf_ray r = ray(0.3, 0.2, 1e6, 0, 0, -lens[q]);
    CHECK(cast(&s, &r, &h));
    if (h.triangle != GF_BVH_MISS)
      CHECK_NEAR((double)h.t * lens[q], 1e6 - 1, 1e6 * 1e-6);
    r = ray(0.3, 0.2, 3, 0.01 * lens[q], 0.02 * lens[q], -lens[q]);
    CHECK(cast(&s, &r, &h));
    if (h.triangle != GF_BVH_MISS)
      CHECK_NEAR((double)h.t * lens[q], 2, 2e-6);
  }
  /* Tiny distances: an origin 1e-6 above the top face. */
  gf_ray r = ray(0.3, 0.2, 1 + 1e-6, 0, 0, -1);
  CHECK(cast(&s, &r, &h));
  CHECK_NEAR(h.t, 1e-6, 1e-7);
  /* Invalid rays miss and say so. */
  gf_ray bad[4] = {ray(0.3, 0.2, 5, 0, 0, 0), ray(NAN, 0, 5, 0, 0, -1),
                   ray(0, 0, 5, 0, INFINITY, -1), ray(0, 0, 5, NAN, 0, -1)};
  for (int q = 0; q < 4; q++) {
    CHECK(!gf_bvh_intersect(s.bvh, &bad[q], &h));
    CHECK(h.triangle == GF_BVH_MISS);
    CHECK(!gf_bvh_occluded(s.bvh, &bad[q]));
  }
  scene_free(&s);
}

/* Watertight: rays aimed exactly at every vertex and every edge midpoint of
 * a closed convex mesh from outside (along the line through the centre, so
 * the aimed point is the first hit) all hit, near the aimed point. */
static void test_watertight(const char *name, gf_mesh *m) {
  scene s;
  if (!scene_make(m, &s))
    return;
  uint64_t rng = 5;
  size_t aimed = 0, missed = 0, far = 0;
  gf_hit h;
  for (size_t f = 0; f < m->face_count; f++)
    for (int e = 0; e < 3; e++) {
      const float *a = s.pos + 3 * m->faces[3 * f + e],
                  *b = s.pos + 3 * m->faces[3 * f + (e + 1) % 3];
      for (int mid = 0; mid < 2; mid++) {
        double p[3];
        for (int k = 0; k < 3; k++)
          p[k] = mid ? 0.5 * ((double)a[k] + b[k]) : a[k];
        double k0 = 2 + 3 * tu_rand(&rng);
        gf_ray r = ray(p[0] * k0, p[1] * k0, p[2] * k0, -p[0], -p[1], -p[2]);
        aimed++;
        double q[3];
        if (!cast(&s, &r, &h))
          missed++;
        else if (hit_point(&r, &h, q), dist(q, p) > 1e-5)
          far++;
      }
    }
  printf("%s: %zu rays aimed at vertices and edge midpoints: missed %zu, off target %zu\n", name,
         aimed, missed, far);
  CHECK_INT(missed, 0);
  CHECK_INT(far, 0);
  /* Random chords and grazing rays (tangent to the circumscribed sphere of
   * radius 1, and at 0.999 and 0.99999: through the mesh's facets near the
   * silhouette): only the comparison with brute force is asserted. */
  for (int i = 0; i < 3000; i++) {
    double o[3], d[3], len = 0;
    for (int k = 0; k < 3; k++) {
      o[k] = 6 * (tu_rand(&rng) - 0.5);
      d[k] = tu_rand(&rng) - 0.5;
    }
    if (i % 3 == 0) {
      /* Make the ray's distance to the centre exactly rho. */
      double rho = i % 9 == 0 ? 1.0 : i % 9 == 3 ? 0.999 : 0.99999;
      double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2],
             od = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
      double c[3];
      for (int k = 0; k < 3; k++)
        c[k] = o[k] - od / dd * d[k]; /* closest point to 0 */
      for (int k = 0; k < 3; k++)
        len += c[k] * c[k];
      len = sqrt(len);
      for (int k = 0; k < 3; k++)
        o[k] = c[k] / len * rho - 3 * d[k];
    }
    gf_ray r = ray(o[0], o[1], o[2], d[0], d[1], d[2]);
    cast(&s, &r, &h);
  }
  scene_free(&s);
}

/* ---- Tracer -------------------------------------------------------------- */

static size_t tr_nonfinite;

static int finite_hit(const gf_trace_hit *h) {
  if (!h->hit)
    return 1;
  int ok = isfinite(h->t);
  for (int k = 0; k < 3; k++)
    ok = ok && isfinite(h->position[k]) && isfinite(h->normal[k]);
  return ok && isfinite(h->uv[0]) && isfinite(h->uv[1]);
}

/* All three modes: no NaN, never behind the origin; returns refine's hit. */
static int trace_all(const gf_tracer *tr, const gf_trace_ray *r, gf_trace_hit *out) {
  for (int m = 0; m < 3; m++) {
    gf_trace_hit h;
    int hit = gf_tracer_trace(tr, r, (gf_lookup)m, &h);
    if (hit != h.hit || !finite_hit(&h))
      tr_nonfinite++;
    if (hit && !(h.t > r->tmin && (r->tmax == 0 || h.t <= r->tmax)))
      tr_nonfinite++;
    if (m == GF_LOOKUP_REFINE)
      *out = h;
  }
  return out->hit;
}

typedef struct tally {
  size_t rays, disagree, t_bad;
  double t_err;
} tally;

/* Refine against the brute-force cast on the image's mesh: the watertight
 * test on every triangle (tu_mesh_hit_exact), the first hit refine promises
 * (gf/trace.h). t tolerance: 1e-9 of the diagonal in ray units. */
static void against_brute(const gf_tracer *tr, const gf_gimage *g, const gf_trace_ray *r,
                          double diag, tally *t) {
  gf_trace_hit h;
  int hit = trace_all(tr, r, &h);
  double bt;
  uint32_t tri;
  int bh = tu_mesh_hit_exact(g, r->origin, r->direction, r->tmin, &bt, &tri);
  t->rays++;
  if (hit != bh) {
    t->disagree++;
    return;
  }
  if (!hit)
    return;
  double len = sqrt(r->direction[0] * r->direction[0] + r->direction[1] * r->direction[1] +
                    r->direction[2] * r->direction[2]);
  double e = fabs(h.t - bt) * len / diag;
  if (e > t->t_err)
    t->t_err = e;
  if (e > 1e-9 && t->t_bad++ < 3)
    printf("  refine t %.17g vs brute t %.17g (triangle %u): o %.17g %.17g %.17g d %.17g %.17g "
           "%.17g\n",
           h.t, bt, tri, r->origin[0], r->origin[1], r->origin[2], r->direction[0], r->direction[1],
           r->direction[2]);
}

static gf_trace_ray tray(const double o[3], const double d[3], double tmin) {
  gf_trace_ray r;
  memcpy(r.origin, o, sizeof r.origin);
  memcpy(r.direction, d, sizeof r.direction);
  r.tmin = tmin;
  r.tmax = 0;
  return r;
}

static void test_tracer(void) {
  gf_gimage *g = tu_sphere_gimage(17);
  gf_field *f = NULL;
  gf_tracer *tr = NULL;
  gf_error err = {0};
  CHECK_OK(tu_tracer_build(g, 6, &f, &tr, &err), &err);
  if (!tr) {
    gf_gimage_free(g);
    return;
  }
  gf_tracer_info info;
  gf_tracer_get_info(tr, &info);
  double diag = info.diagonal;
  tally axis = {0}, samples = {0}, surf = {0}, grazing = {0}, dist = {0};
  /* Axis-aligned rays (two zero components, some -0.0) on a 21 x 21 grid
   * across the box, from each of the six sides. */
  for (int side = 0; side < 6; side++)
    for (int i = 0; i <= 20; i++)
      for (int j = 0; j <= 20; j++) {
        int k = side / 2, a = (k + 1) % 3, b = (k + 2) % 3;
        double o[3], d[3] = {0, 0, 0};
        o[a] = info.box_min[a] + (info.box_max[a] - info.box_min[a]) * i / 20.0;
        o[b] = info.box_min[b] + (info.box_max[b] - info.box_min[b]) * j / 20.0;
        o[k] = side & 1 ? 3 : -3;
        d[k] = side & 1 ? -1 : 1;
        if ((i + j) & 1)
          d[a] = -0.0;
        gf_trace_ray r = tray(o, d, 0);
        against_brute(tr, g, &r, diag, &axis);
      }
  /* Rays exactly through sample points: from sample i through sample j,
   * and from far outside along that line. */
  uint32_t S = info.samples;
  uint64_t rng = 9;
  for (int q = 0; q < 2000; q++) {
    uint32_t i = (uint32_t)(tu_rand(&rng) * S), j = (uint32_t)(tu_rand(&rng) * S);
    double a[3], b[3], d[3], o[3];
    gf_tracer_sample_position(tr, i, a);
    gf_tracer_sample_position(tr, j, b);
    for (int k = 0; k < 3; k++)
      d[k] = b[k] - a[k];
    if (d[0] == 0 && d[1] == 0 && d[2] == 0)
      continue;
    for (int k = 0; k < 3; k++)
      o[k] = q & 1 ? a[k] - 5 * d[k] : a[k];
    gf_trace_ray r = tray(o, d, 0);
    against_brute(tr, g, &r, diag, &samples);
  }
  /* Origins on the surface: at pixels (vertices of the image's mesh) and at
   * quad centres, outward (a miss: the sphere is convex) and inward (the far
   * side), tmin a hair (1e-9 of the diagonal). */
  uint32_t N = g->size;
  for (uint32_t y = 1; y + 1 < N; y += 2)
    for (uint32_t x = 1; x + 1 < N; x += 2) {
      double p[3], d[3];
      for (int k = 0; k < 3; k++)
        p[k] = g->positions[3 * (y * N + x) + k];
      for (int dir = 0; dir < 2; dir++) {
        for (int k = 0; k < 3; k++)
          d[k] = (dir ? -1 : 1) * p[k] + 0.1 * (tu_rand(&rng) - 0.5);
        gf_trace_ray r = tray(p, d, 1e-9 * diag);
        against_brute(tr, g, &r, diag, &surf);
      }
    }
  /* Grazing: tangent to the sphere's mesh near the silhouette (distance
   * 0.999 .. 1 from the centre). Refine cannot see features thinner than a
   * field cell (gf/trace.h): disagreement is measured, bounded loosely. */
  for (int q = 0; q < 1500; q++) {
    double o[3], d[3], c[3], len = 0;
    for (int k = 0; k < 3; k++) {
      o[k] = 2 * (tu_rand(&rng) - 0.5);
      d[k] = tu_rand(&rng) - 0.5;
    }
    double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2],
           od = o[0] * d[0] + o[1] * d[1] + o[2] * d[2];
    for (int k = 0; k < 3; k++)
      c[k] = o[k] - od / dd * d[k];
    for (int k = 0; k < 3; k++)
      len += c[k] * c[k];
    len = sqrt(len);
    double rho = 0.999 + 0.001 * tu_rand(&rng);
    for (int k = 0; k < 3; k++)
      o[k] = c[k] / len * rho - 3 * d[k];
    gf_trace_ray r = tray(o, d, 0);
    against_brute(tr, g, &r, diag, &grazing);
  }
  /* Distances: origins 1e3 and 1e6 diagonals away, |d| from 1e-20 to 1e20. */
  double far[2] = {1e3, 1e6}, lens[3] = {1e-20, 1, 1e20};
  for (int q = 0; q < 300; q++) {
    double tgt[3], o[3], d[3], u[3], ul = 0;
    for (int k = 0; k < 3; k++) {
      tgt[k] = 0.8 * (tu_rand(&rng) - 0.5);
      u[k] = tu_rand(&rng) - 0.5;
      ul += u[k] * u[k];
    }
    ul = sqrt(ul);
    double D = far[q % 2] * diag, L = lens[q % 3];
    for (int k = 0; k < 3; k++) {
      o[k] = tgt[k] + D * u[k] / ul;
      d[k] = (tgt[k] - o[k]) / D * L;
    }
    gf_trace_ray r = tray(o, d, 0);
    against_brute(tr, g, &r, diag, &dist);
  }
  tally *all[5] = {&axis, &samples, &surf, &grazing, &dist};
  const char *names[5] = {"axis-aligned", "through samples", "origin on surface", "grazing",
                          "far / tiny / huge |d|"};
  for (int q = 0; q < 5; q++)
    printf("tracer %-22s rays %5zu: refine vs brute hit/miss disagree %zu, max |dt| %.2e of the "
           "diagonal (%zu above 1e-9)\n",
           names[q], all[q]->rays, all[q]->disagree, all[q]->t_err, all[q]->t_bad);
  CHECK_INT(axis.disagree, 0);
  CHECK_INT(samples.disagree, 0);
  CHECK_INT(surf.disagree, 0);
  CHECK(grazing.disagree * 20 <= grazing.rays); /* <= 5 %: sub-cell slivers at the silhouette */
  CHECK_INT(dist.disagree, 0);
  /* Every refine hit is the mesh's first: among them the axis-aligned rays
   * through the fold point uv (0, 1/2) of the octahedral sphere (the point
   * (-1, 0, 0)), where the window of the walk holds only an edge-on
   * triangle through the point and the next crossing, 2.8e-3 of the
   * diagonal behind it. */
  for (int q = 0; q < 5; q++)
    CHECK_INT(all[q]->t_bad, 0);
  /* Refine's own case, exactly: o (-3, 0, 0), d (1, 0, 0) hits the vertex
   * (-1, 0, 0) at t = 2. */
  {
    double o3[3] = {-3, 0, 0}, d3[3] = {1, 0, 0};
    gf_trace_ray r = tray(o3, d3, 0);
    gf_trace_hit h;
    CHECK(gf_tracer_trace(tr, &r, GF_LOOKUP_REFINE, &h));
    CHECK(h.t == 2.0);
  }
  /* Invalid rays: zero, NaN, Inf directions and origins, origins at 1e300. */
  double z[3] = {0, 0, 0}, o[3] = {0.1, 0.2, 5}, dn[3] = {NAN, 0, -1}, di[3] = {0, INFINITY, -1},
         on[3] = {NAN, 0, 5}, oh[3] = {1e300, 1e300, 1e300}, dh[3] = {-1, -1, -1},
         dd[3] = {0, 0, -1e-310};
  gf_trace_ray bad[6] = {tray(o, z, 0),   tray(o, dn, 0),  tray(o, di, 0),
                         tray(on, dh, 0), tray(oh, dh, 0), tray(o, dd, 0)};
  for (int q = 0; q < 6; q++) {
    gf_trace_hit h;
    trace_all(tr, &bad[q], &h);
    if (q < 4)
      CHECK(!h.hit);
  }
  printf("tracer: non-finite or behind-origin results: %zu\n", tr_nonfinite);
  CHECK_INT(tr_nonfinite, 0);
  gf_tracer_free(tr);
  gf_field_free(f);
  gf_gimage_free(g);
}

int main(void) {
  test_cube();
  test_watertight("cube", gf_synth_cube(4));
  test_watertight("sphere", gf_synth_sphere(3));
  test_tracer();
  printf("bvh: %zu queries, %zu disagreements with brute force, %zu non-finite\n", bvh_queries,
         bvh_disagree, bvh_nonfinite);
  CHECK_INT(bvh_disagree, 0);
  CHECK_INT(bvh_nonfinite, 0);
  return gf_test_finish("test_stress_rays");
}
