/* The runtime lookup, run time against error: for each mesh, the whole
 * pipeline in process (gf_param_build, gf_gimage_build at N, gf_field_build
 * for each n, gf_pack_build quantized, read back, gf_tracer_from_pack: what
 * the renderer loads), then every lookup mode on two ray sets against exact
 * ray casting (gf_bvh) on the original mesh and on the geometry image's mesh:
 *   chords   - uniformly random chords of the field's box (two points
 *              uniform by area on its surface), from outside the box;
 *   mirror   - reflection rays off a mirror ball beside the object, seen by
 *              a camera (the paper's "heads around a mirror ball" layout),
 *              kept when they reach the object's box.
 * Reported per (mesh, ray set, n, mode): hit/miss disagreement (%), median
 * and 99th-percentile position error over rays both hit (fractions of the
 * mesh's bounding-box diagonal), nanoseconds per query (single thread,
 * its CPU time, median of repeated runs), bytes of the .gfp. Rows "bvh-*" give the exact
 * ray casting's own cost. One CSV line per row on stdout's table and in the
 * CSV file. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bench_util.h"
#include "gf/bvh.h"
#include "gf/field.h"
#include "gf/gimage.h"
#include "gf/io.h"
#include "gf/mesh.h"
#include "gf/pack.h"
#include "gf/param.h"
#include "gf/trace.h"
#include "synthetic.h"

static uint64_t rng_state = 0x9E3779B97F4A7C15ull;
static double rnd(void) {
  rng_state = rng_state * 6364136223846793005ull + 1442695040888963407ull;
  return (double)(rng_state >> 11) / 9007199254740992.0;
}

static double quantile(double *v, size_t n, double q) {
  if (n == 0)
    return NAN;
  qsort(v, n, sizeof *v, bench_cmp_double);
  size_t i = (size_t)floor(q * (n - 1) + 0.5);
  return v[i];
}

typedef struct ray_set {
  const char *name;
  size_t count;
  double *o, *d; /* 3 per ray */
} ray_set;

typedef struct ref_hits {
  unsigned char *hit;
  double *p; /* 3 per ray */
  double seconds;
} ref_hits;

/* A point uniform by area on the box's surface. */
static void box_point(const double lo[3], const double hi[3], double p[3]) {
  double e[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  double a[3] = {e[1] * e[2], e[0] * e[2], e[0] * e[1]};
  double s = rnd() * (a[0] + a[1] + a[2]);
  int k = s < a[0] ? 0 : s < a[0] + a[1] ? 1 : 2;
  for (int m = 0; m < 3; m++)
    p[m] = lo[m] + rnd() * e[m];
  p[k] = rnd() < 0.5 ? lo[k] : hi[k];
}

static void make_chords(ray_set *rs, size_t count, const double lo[3], const double hi[3]) {
  rs->name = "chords";
  rs->count = count;
  rs->o = malloc(count * 3 * sizeof(double));
  rs->d = malloc(count * 3 * sizeof(double));
  for (size_t i = 0; i < count; i++) {
    double a[3], b[3];
    do {
      box_point(lo, hi, a);
      box_point(lo, hi, b);
    } while ((a[0] == b[0] && a[1] == b[1]) && a[2] == b[2]);
    for (int k = 0; k < 3; k++) {
      rs->d[3 * i + k] = b[k] - a[k];
      rs->o[3 * i + k] = a[k] - 0.25 * (b[k] - a[k]);
    }
  }
}

static int slab(const double o[3], const double d[3], const double lo[3], const double hi[3]) {
  double t0 = 0, t1 = INFINITY;
  for (int k = 0; k < 3; k++) {
    if (d[k] == 0) {
      if (o[k] < lo[k] || o[k] > hi[k])
        return 0;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) {
      double s = a;
      a = b;
      b = s;
    }
    if (a > t0)
      t0 = a;
    if (b < t1)
      t1 = b;
  }
  return t0 <= t1;
}

/* A mirror ball of radius 0.4 D at D to the object's +x side; a camera in
 * front of the ball and a little above; reflection rays that reach the box. */
static void make_mirror(ray_set *rs, size_t count, const double lo[3], const double hi[3]) {
  rs->name = "mirror";
  rs->o = malloc(count * 3 * sizeof(double));
  rs->d = malloc(count * 3 * sizeof(double));
  double c[3], D = 0;
  for (int k = 0; k < 3; k++) {
    c[k] = 0.5 * (lo[k] + hi[k]);
    D += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  }
  D = sqrt(D);
  double rho = 0.4 * D;
  double M[3] = {c[0] + D, c[1], c[2]};
  double E[3] = {M[0] - 0.3 * D, M[1] - 2.5 * D, M[2] + 0.4 * D};
  size_t n = 0;
  for (size_t tries = 0; n < count && tries < 400 * count; tries++) {
    /* A camera ray toward a random point of the ball's silhouette disk. */
    double w[3], len = 0;
    for (int k = 0; k < 3; k++)
      w[k] = M[k] - E[k], len += w[k] * w[k];
    len = sqrt(len);
    for (int k = 0; k < 3; k++)
      w[k] /= len;
    double u[3] = {-w[1], w[0], 0}, ul = sqrt(u[0] * u[0] + u[1] * u[1]);
    for (int k = 0; k < 3; k++)
      u[k] /= ul;
    double v[3] = {w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2], w[0] * u[1] - w[1] * u[0]};
    double r = rho * 1.05 * sqrt(rnd()), phi = 2 * 3.14159265358979 * rnd();
    double target[3], dir[3];
    for (int k = 0; k < 3; k++) {
      target[k] = M[k] + r * (cos(phi) * u[k] + sin(phi) * v[k]);
      dir[k] = target[k] - E[k];
    }
    double oc[3] = {E[0] - M[0], E[1] - M[1], E[2] - M[2]};
    double A = dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2];
    double B = oc[0] * dir[0] + oc[1] * dir[1] + oc[2] * dir[2];
    double C = oc[0] * oc[0] + oc[1] * oc[1] + oc[2] * oc[2] - rho * rho;
    double disc = B * B - A * C;
    if (disc <= 0)
      continue;
    double t = (-B - sqrt(disc)) / A;
    double P[3], N[3], I[3], R[3], il = 0;
    for (int k = 0; k < 3; k++) {
      P[k] = E[k] + t * dir[k];
      N[k] = (P[k] - M[k]) / rho;
      il += dir[k] * dir[k];
    }
    il = sqrt(il);
    for (int k = 0; k < 3; k++)
      I[k] = dir[k] / il;
    double dn = I[0] * N[0] + I[1] * N[1] + I[2] * N[2];
    for (int k = 0; k < 3; k++)
      R[k] = I[k] - 2 * dn * N[k];
    if (!slab(P, R, lo, hi))
      continue;
    for (int k = 0; k < 3; k++) {
      rs->o[3 * n + k] = P[k];
      rs->d[3 * n + k] = R[k] * D; /* t in units of the diagonal */
    }
    n++;
  }
  rs->count = n;
}

static void reference(const gf_bvh *bvh, const ray_set *rs, ref_hits *h) {
  h->hit = calloc(rs->count, 1);
  h->p = malloc(rs->count * 3 * sizeof(double));
  double t0 = bench_thread_cpu();
  for (size_t i = 0; i < rs->count; i++) {
    gf_ray r;
    for (int k = 0; k < 3; k++) {
      r.org[k] = (float)rs->o[3 * i + k];
      r.dir[k] = (float)rs->d[3 * i + k];
    }
    r.tmin = 0;
    r.tmax = INFINITY;
    gf_hit hit;
    if (gf_bvh_intersect(bvh, &r, &hit)) {
      h->hit[i] = 1;
      for (int k = 0; k < 3; k++)
        h->p[3 * i + k] = (double)r.org[k] + (double)hit.t * r.dir[k];
    }
  }
  h->seconds = bench_thread_cpu() - t0;
}

typedef struct stats {
  double disagree, median, p99;
} stats;

static stats compare(const ray_set *rs, const unsigned char *hit, const double *p,
                     const ref_hits *ref, double diag) {
  stats s;
  size_t dis = 0, both = 0;
  double *err = malloc((rs->count + 1) * sizeof(double));
  for (size_t i = 0; i < rs->count; i++) {
    if (hit[i] != ref->hit[i])
      dis++;
    if (hit[i] && ref->hit[i]) {
      double e = 0;
      for (int k = 0; k < 3; k++) {
        double x = p[3 * i + k] - ref->p[3 * i + k];
        e += x * x;
      }
      err[both++] = sqrt(e) / diag;
    }
  }
  s.disagree = 100.0 * dis / (rs->count ? rs->count : 1);
  s.median = quantile(err, both, 0.5);
  s.p99 = quantile(err, both, 0.99);
  free(err);
  return s;
}

static FILE *csv;

static void row(const char *mesh, const char *set, int n, const char *mode, size_t queries, stats g,
                stats m, double ns, unsigned long long bytes, double field_s) {
  printf("%-18s %-7s %3d %-10s %6.3f %9.2e %9.2e %6.3f %9.2e %9.2e %8.1f %11llu %7.2f\n", mesh, set,
         n, mode, g.disagree, g.median, g.p99, m.disagree, m.median, m.p99, ns, bytes, field_s);
  fprintf(csv, "%s,%s,%d,%s,%zu,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%llu,%.6g\n", mesh, set, n, mode,
          queries, g.disagree, g.median, g.p99, m.disagree, m.median, m.p99, ns, bytes, field_s);
  fflush(stdout);
  fflush(csv);
}

static int run_mesh(const char *name, gf_mesh *mesh, uint32_t N, const int *ns, int n_count,
                    size_t rays, int runs) {
  gf_error err = {0};
  gf_param_options po = {0};
  po.keep_largest = 1;
  gf_mesh *uv = NULL;
  double t0 = bench_thread_cpu();
  if (gf_param_build(mesh, &po, &uv, NULL, NULL, &err)) {
    fprintf(stderr, "bench_pack: %s: param: %s\n", name, err.message);
    return 1;
  }
  gf_gimage_options go = {0};
  go.size = N;
  gf_gimage *g = NULL;
  if (gf_gimage_build(uv, &go, &g, NULL, &err)) {
    fprintf(stderr, "bench_pack: %s: gimage: %s\n", name, err.message);
    gf_mesh_free(uv);
    return 1;
  }
  fprintf(stderr, "bench_pack: %s: %zu faces, param + %ux%u image in %.2f s\n", name,
          mesh->face_count, N, N, bench_thread_cpu() - t0);
  gf_mesh_free(uv);
  gf_mesh *gm = NULL;
  gf_bvh *bvh_mesh = NULL, *bvh_gimage = NULL;
  if (gf_gimage_to_mesh(g, &gm, &err) || gf_bvh_build_mesh(mesh, NULL, &bvh_mesh, &err) ||
      gf_bvh_build_mesh(gm, NULL, &bvh_gimage, &err)) {
    fprintf(stderr, "bench_pack: %s: %s\n", name, err.message);
    return 1;
  }
  gf_mesh_free(gm);
  float flo[3], fhi[3];
  if (gf_field_box(g, flo, fhi, &err)) {
    fprintf(stderr, "bench_pack: %s: %s\n", name, err.message);
    return 1;
  }
  /* The field's box is in the image's local frame; rays are in object space. */
  double lo[3] = {g->origin[0] + flo[0], g->origin[1] + flo[1], g->origin[2] + flo[2]};
  double hi[3] = {g->origin[0] + fhi[0], g->origin[1] + fhi[1], g->origin[2] + fhi[2]};
  double mlo[3], mhi[3], diag = 0;
  gf_mesh_bounds(mesh, mlo, mhi);
  for (int k = 0; k < 3; k++)
    diag += (mhi[k] - mlo[k]) * (mhi[k] - mlo[k]);
  diag = sqrt(diag);

  ray_set sets[2];
  make_chords(&sets[0], rays, lo, hi);
  make_mirror(&sets[1], rays, lo, hi);
  ref_hits ref_g[2], ref_m[2];
  for (int s = 0; s < 2; s++) {
    reference(bvh_gimage, &sets[s], &ref_g[s]);
    reference(bvh_mesh, &sets[s], &ref_m[s]);
    stats z = {0, 0, 0};
    stats gm_vs_m = compare(&sets[s], ref_g[s].hit, ref_g[s].p, &ref_m[s], diag);
    row(name, sets[s].name, 0, "bvh-gimage", sets[s].count, z, gm_vs_m,
        1e9 * ref_g[s].seconds / sets[s].count, (unsigned long long)gf_bvh_memory(bvh_gimage), 0);
    row(name, sets[s].name, 0, "bvh-mesh", sets[s].count, gm_vs_m, z,
        1e9 * ref_m[s].seconds / sets[s].count, (unsigned long long)gf_bvh_memory(bvh_mesh), 0);
  }

  for (int ni = 0; ni < n_count; ni++) {
    gf_field_options fo = {0};
    fo.n = (uint32_t)ns[ni];
    gf_field *f = NULL;
    double tf = bench_thread_cpu();
    if (gf_field_build(g, &fo, &f, NULL, &err)) {
      fprintf(stderr, "bench_pack: %s: n = %d: %s\n", name, ns[ni], err.message);
      continue;
    }
    tf = bench_thread_cpu() - tf;
    void *data = NULL;
    size_t size = 0;
    gf_pack *pack = NULL;
    gf_tracer *tr = NULL;
    if (gf_pack_build(g, f, NULL, &data, &size, NULL, &err) ||
        gf_pack_read_memory(data, size, name, NULL, &pack, &err) ||
        gf_tracer_from_pack(pack, &tr, &err)) {
      fprintf(stderr, "bench_pack: %s: n = %d: %s\n", name, ns[ni], err.message);
      gf_field_free(f);
      gf_free(data);
      gf_pack_free(pack);
      continue;
    }
    gf_field_free(f);
    gf_free(data);
    gf_pack_free(pack);
    for (int s = 0; s < 2; s++) {
      const ray_set *rs = &sets[s];
      unsigned char *hit = calloc(rs->count + 1, 1);
      double *p = malloc((rs->count + 1) * 3 * sizeof(double));
      for (int mode = 0; mode < 3; mode++) {
        double *times = malloc(runs * sizeof(double));
        for (int r = 0; r < runs; r++) {
          double ts = bench_thread_cpu();
          for (size_t i = 0; i < rs->count; i++) {
            gf_trace_ray ray = {{rs->o[3 * i], rs->o[3 * i + 1], rs->o[3 * i + 2]},
                                {rs->d[3 * i], rs->d[3 * i + 1], rs->d[3 * i + 2]},
                                0,
                                0};
            gf_trace_hit h;
            hit[i] = (unsigned char)gf_tracer_trace(tr, &ray, (gf_lookup)mode, &h);
            memcpy(p + 3 * i, h.position, sizeof h.position);
          }
          times[r] = bench_thread_cpu() - ts;
        }
        double ns_q = 1e9 * quantile(times, runs, 0.5) / (rs->count ? rs->count : 1);
        free(times);
        stats sg = compare(rs, hit, p, &ref_g[s], diag);
        stats sm = compare(rs, hit, p, &ref_m[s], diag);
        row(name, rs->name, ns[ni], gf_lookup_name((gf_lookup)mode), rs->count, sg, sm, ns_q,
            (unsigned long long)size, tf);
      }
      free(hit);
      free(p);
    }
    gf_tracer_free(tr);
  }
  for (int s = 0; s < 2; s++) {
    free(sets[s].o);
    free(sets[s].d);
    free(ref_g[s].hit);
    free(ref_g[s].p);
    free(ref_m[s].hit);
    free(ref_m[s].p);
  }
  gf_bvh_free(bvh_mesh);
  gf_bvh_free(bvh_gimage);
  gf_gimage_free(g);
  return 0;
}

int main(int argc, char **argv) {
  const char *out = NULL,
             *meshes = "closed-spot.obj,genus-bob.obj";
  const char *nlist = "8,12,16,24,32";
  uint32_t N = 257;
  size_t rays = 20000;
  int runs = 5;
  for (int i = 1; i < argc; i++) {
    if (strcmp(argv[i], "--meshes") == 0 && i + 1 < argc)
      meshes = argv[++i];
    else if (strcmp(argv[i], "--n") == 0 && i + 1 < argc)
      nlist = argv[++i];
    else if (strcmp(argv[i], "--size") == 0 && i + 1 < argc)
      N = (uint32_t)atoi(argv[++i]);
    else if (strcmp(argv[i], "--rays") == 0 && i + 1 < argc)
      rays = (size_t)atol(argv[++i]);
    else if (strcmp(argv[i], "--runs") == 0 && i + 1 < argc)
      runs = atoi(argv[++i]);
    else if (!out)
      out = argv[i];
    else {
      fprintf(stderr, "usage: bench_pack OUT.csv [--meshes a.obj,b.obj|synthetic] [--n 8,12] "
                      "[--size N] [--rays K] [--runs R]\n");
      return 2;
    }
  }
  if (!out)
    out = "pack.csv";
  if (runs < 1)
    runs = 1;
  int ns[16], n_count = 0;
  for (const char *s = nlist; *s && n_count < 16;) {
    ns[n_count++] = atoi(s);
    const char *c = strchr(s, ',');
    if (!c)
      break;
    s = c + 1;
  }
  csv = fopen(out, "w");
  if (!csv) {
    perror(out);
    return 1;
  }
  fprintf(csv, "mesh,rays,n,mode,queries,disagree_gimage_pct,median_gimage,p99_gimage,"
               "disagree_mesh_pct,median_mesh,p99_mesh,ns_per_query,bytes,field_seconds\n");
  printf("method: %u^2 geometry image; %zu rays a set; lookup times are the median of %d runs "
         "(one thread); errors are fractions of the mesh's bbox diagonal; bytes: quantized .gfp "
         "(bvh rows: BVH memory)\n",
         N, rays, runs);
  printf("%-18s %-7s %3s %-10s %6s %9s %9s %6s %9s %9s %8s %11s %7s\n", "mesh", "rays", "n", "mode",
         "dis%g", "med_g", "p99_g", "dis%m", "med_m", "p99_m", "ns/q", "bytes", "field_s");
  int rc = 0;
  char *list = strdup(meshes);
  for (char *tok = strtok(list, ","); tok; tok = strtok(NULL, ",")) {
    gf_mesh *mesh = NULL;
    gf_error err = {0};
    if (strcmp(tok, "synthetic") == 0) {
      mesh = gf_synth_torus(1.0, 0.35, 96, 48);
    } else {
      /* A path as given, else a name in GF_BENCH_MESHES (a folder) or in
       * the repository's tests/data. */
      const char *dir = getenv("GF_BENCH_MESHES") ? getenv("GF_BENCH_MESHES") : GF_TEST_DATA;
      char path[4096];
      if (strchr(tok, '/'))
        snprintf(path, sizeof path, "%s", tok);
      else
        snprintf(path, sizeof path, "%s/%s", dir, tok);
      if (gf_mesh_read(path, NULL, &mesh, &err)) {
        fprintf(stderr, "bench_pack: %s (skipped)\n", err.message);
        continue;
      }
    }
    char name[64];
    bench_name(tok, name, sizeof name);
    rc |= run_mesh(name, mesh, N, ns, n_count, rays, runs);
    gf_mesh_free(mesh);
  }
  free(list);
  fclose(csv);
  return rc;
}
