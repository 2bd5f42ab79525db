/* gf_param_run: the whole of gf-param, from a validated mesh to a disk on
 * the unit square (gf/param.h).
 *
 * Steps: validate, pick the component, link halfedges; choose the cut
 * (param_cut.c) and cut the disk open (param_disk.c); lay out the border
 * (param_border.c) and split edges that would lie flat on one side; solve for
 * the interior (CGAL in param_cgal.cpp, or gf's stretch minimization in
 * param_stretch.c); round every uv onto the 2^-24 grid and check each
 * triangle's orientation exactly, falling back to a map that is bijective by
 * construction when the method flips; finally read the seam contract back
 * from the output (param_seams.c) as a self-check. */
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "param_cgal.h"
#include "param_internal.h"

/* Default and gain threshold of cut augmentation. */
#define PM_DEFAULT_AUGMENT 8
#define PM_AUGMENT_GAIN 0.02
/* Harmonic maps with less L2 stretch than this are not augmented. */
#define PM_AUGMENT_NEEDED 2.0

static double now(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static const char *const method_names[GF_PARAM_METHOD_COUNT] = {
    "default",  "conformal",          "mean-value", "tutte",
    "authalic", "iterative-authalic", "lscm",       "stretch"};

const char *gf_param_method_name(gf_param_method m) {
  return (unsigned)m < GF_PARAM_METHOD_COUNT ? method_names[m] : "unknown";
}

gf_param_method gf_param_method_from_name(const char *name, int *ok) {
  for (int i = 0; i < GF_PARAM_METHOD_COUNT; i++)
    if (name && !strcmp(name, method_names[i])) {
      if (ok)
        *ok = 1;
      return (gf_param_method)i;
    }
  if (ok)
    *ok = 0;
  return GF_PARAM_METHOD_DEFAULT;
}

gf_status pm_solve(const pm_mesh *disk, const uint8_t *fixed, gf_param_method method,
                   int iterations, int seeded, double *uv, int *iterations_run,
                   pm_stretch_ctx **cache, gf_error *err) {
  *iterations_run = 0;
  if (method == GF_PARAM_STRETCH)
    return pm_stretch_map(disk, fixed, iterations, seeded, uv, iterations_run, cache, err);
  char msg[256] = "";
  int r = pm_cgal_solve(method, disk->nv, disk->pos, disk->nf, disk->faces, fixed, uv,
                        iterations > 0 ? (unsigned)iterations : 0, msg, sizeof msg);
  if (r)
    return gf_error_set(err, r == PM_SOLVE_NOMEM ? GF_ERR_NOMEM : GF_ERR_NUMERIC, "%s", msg);
  if (method == GF_PARAM_ITERATIVE_AUTHALIC)
    *iterations_run = iterations > 0 ? iterations : 15;
  return GF_OK;
}

/* ---- Rounding and the exact check ------------------------------------------ */

static double grid_round(double x) {
  if (!(x > 0))
    return 0; /* NaN too */
  if (x >= 1)
    return 1;
  return (double)llround(x * (double)PM_UV_ONE) / (double)PM_UV_ONE;
}

static size_t count_bad(const pm_mesh *d, const double *uv) {
  size_t bad = 0;
  for (uint32_t f = 0; f < d->nf; f++) {
    const uint32_t *F = d->faces + 3 * (size_t)f;
    if (pm_orient2d(uv + 2 * (size_t)F[0], uv + 2 * (size_t)F[1], uv + 2 * (size_t)F[2]) <= 0)
      bad++;
  }
  return bad;
}

/* Rounds the interior uv onto the grid and nudges the vertices of triangles
 * that rounding made flat or flipped to a neighbouring grid point (or their
 * ring's centre) that makes every incident triangle positive. Returns the
 * number of bad triangles left. */
static size_t round_and_repair(const pm_mesh *d, const uint8_t *fixed, const double *raw,
                               double *uv) {
  size_t nv = d->nv, nf = d->nf;
  for (size_t v = 0; v < nv; v++)
    if (!fixed[v]) {
      uv[2 * v] = grid_round(raw[2 * v]);
      uv[2 * v + 1] = grid_round(raw[2 * v + 1]);
    }
  size_t bad = count_bad(d, uv);
  if (!bad)
    return 0;
  uint32_t *fstart = calloc(nv + 2, sizeof *fstart), *flist = malloc(3 * nf * sizeof *flist);
  if (!fstart || !flist) {
    free(fstart);
    free(flist);
    return bad;
  }
  for (size_t i = 0; i < 3 * nf; i++)
    fstart[d->faces[i] + 1]++;
  for (size_t v = 0; v < nv; v++)
    fstart[v + 1] += fstart[v];
  {
    uint32_t *fill = malloc((nv + 1) * sizeof *fill);
    if (!fill) {
      free(fstart);
      free(flist);
      return bad;
    }
    memcpy(fill, fstart, (nv + 1) * sizeof *fill);
    for (size_t i = 0; i < 3 * nf; i++)
      flist[fill[d->faces[i]]++] = (uint32_t)(i / 3);
    free(fill);
  }
  const double step = 1.0 / (double)PM_UV_ONE;
  for (int pass = 0; pass < 8 && bad; pass++) {
    for (uint32_t f = 0; f < nf; f++) {
      const uint32_t *F = d->faces + 3 * (size_t)f;
      if (pm_orient2d(uv + 2 * (size_t)F[0], uv + 2 * (size_t)F[1], uv + 2 * (size_t)F[2]) > 0)
        continue;
      for (int k = 0; k < 3; k++) {
        uint32_t v = F[k];
        if (fixed[v])
          continue;
        double keep[2] = {uv[2 * (size_t)v], uv[2 * (size_t)v + 1]};
        double cand[11][2];
        int nc = 0;
        for (int dx = -1; dx <= 1; dx++)
          for (int dy = -1; dy <= 1; dy++)
            if (dx || dy) {
              cand[nc][0] = keep[0] + dx * step;
              cand[nc++][1] = keep[1] + dy * step;
            }
        { /* centre of the ring's vertices */
          double cx = 0, cy = 0;
          int n = 0;
          for (uint32_t i = fstart[v]; i < fstart[v + 1]; i++)
            for (int j = 0; j < 3; j++) {
              uint32_t w = d->faces[3 * (size_t)flist[i] + j];
              if (w == v)
                continue;
              cx += uv[2 * (size_t)w];
              cy += uv[2 * (size_t)w + 1];
              n++;
            }
          if (n) {
            cand[nc][0] = grid_round(cx / n);
            cand[nc++][1] = grid_round(cy / n);
          }
        }
        for (int c = 0; c < nc; c++) {
          if (!(cand[c][0] > 0 && cand[c][0] < 1 && cand[c][1] > 0 && cand[c][1] < 1))
            continue;
          uv[2 * (size_t)v] = cand[c][0];
          uv[2 * (size_t)v + 1] = cand[c][1];
          int ok = 1;
          for (uint32_t i = fstart[v]; i < fstart[v + 1] && ok; i++) {
            const uint32_t *G = d->faces + 3 * (size_t)flist[i];
            ok = pm_orient2d(uv + 2 * (size_t)G[0], uv + 2 * (size_t)G[1], uv + 2 * (size_t)G[2]) >
                 0;
          }
          if (ok)
            break;
          uv[2 * (size_t)v] = keep[0];
          uv[2 * (size_t)v + 1] = keep[1];
        }
      }
    }
    bad = count_bad(d, uv);
  }
  free(fstart);
  free(flist);
  return bad;
}

/* ---- Validation ------------------------------------------------------------ */

static uint32_t uf_find(uint32_t *p, uint32_t x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

static double tri_area(const double *P, const uint32_t *F) {
  const double *a = P + 3 * (size_t)F[0], *b = P + 3 * (size_t)F[1], *c = P + 3 * (size_t)F[2];
  double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
         z = u[0] * v[1] - u[1] * v[0];
  return 0.5 * sqrt(x * x + y * y + z * z);
}

/* Checks `in` and builds the work mesh of the chosen component. */
static gf_status prepare(const gf_mesh *in, const gf_param_options *o, pm_mesh *w,
                         gf_param_report *r, gf_error *err) {
  size_t nv = in->vertex_count, nf = in->face_count;
  if (nf == 0)
    return gf_error_set(err, GF_ERR_INVALID, "the mesh has no faces");
  if (nv > GF_MESH_MAX_ELEMENTS || nf > GF_MESH_MAX_ELEMENTS)
    return gf_error_set(err, GF_ERR_LIMIT, "the mesh exceeds %zu elements",
                        (size_t)GF_MESH_MAX_ELEMENTS);
  for (size_t v = 0; v < nv; v++) {
    const double *p = in->positions + 3 * v;
    if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
      return gf_error_set(err, GF_ERR_INVALID, "vertex %zu has a non-finite coordinate", v);
  }
  for (size_t f = 0; f < nf; f++) {
    const uint32_t *F = in->faces + 3 * f;
    for (int k = 0; k < 3; k++)
      if (F[k] >= nv)
        return gf_error_set(err, GF_ERR_INVALID, "face %zu names vertex %u of %zu", f, F[k], nv);
    if (F[0] == F[1] || F[1] == F[2] || F[2] == F[0])
      return gf_error_set(err, GF_ERR_INVALID, "face %zu uses a vertex twice", f);
  }
  /* Components through shared vertices. */
  uint32_t *uf = malloc((nv + 1) * sizeof *uf);
  uint32_t *fsize = calloc(nv + 1, sizeof *fsize);
  uint32_t *ffirst = malloc((nv + 1) * sizeof *ffirst);
  uint32_t *map = malloc((nv + 1) * sizeof *map);
  gf_status s = GF_OK;
  if (!uf || !fsize || !ffirst || !map)
    goto nomem;
  for (size_t v = 0; v < nv; v++)
    uf[v] = (uint32_t)v, ffirst[v] = PM_NONE;
  for (size_t f = 0; f < nf; f++) {
    const uint32_t *F = in->faces + 3 * f;
    for (int k = 1; k < 3; k++) {
      uint32_t a = uf_find(uf, F[0]), b = uf_find(uf, F[k]);
      if (a != b)
        uf[a < b ? b : a] = a < b ? a : b;
    }
  }
  size_t comps = 0;
  uint32_t best = PM_NONE;
  for (size_t f = 0; f < nf; f++) {
    uint32_t c = uf_find(uf, in->faces[3 * f]);
    if (fsize[c]++ == 0) {
      comps++;
      ffirst[c] = (uint32_t)f;
    }
  }
  for (size_t v = 0; v < nv; v++) {
    if (uf[v] != v || !fsize[v])
      continue;
    if (best == PM_NONE || fsize[v] > fsize[best] ||
        (fsize[v] == fsize[best] && ffirst[v] < ffirst[best]))
      best = (uint32_t)v;
  }
  r->input_components = comps;
  if (comps > 1 && !o->keep_largest) {
    s = gf_error_set(err, GF_ERR_INVALID,
                     "the mesh has %zu connected components (the largest has %u of %zu faces); "
                     "gf-param maps one: keep the largest or split the mesh",
                     comps, fsize[best], nf);
    goto done;
  }
  /* The work mesh: the component's faces in order, vertices by first use. */
  for (size_t v = 0; v < nv; v++)
    map[v] = PM_NONE;
  if (in->normals)
    w->normals = malloc(1);
  if (in->colors)
    w->colors = malloc(1);
  s = pm_mesh_reserve(w, nv, fsize[best], err);
  if (s)
    goto done;
  for (size_t f = 0; f < nf; f++) {
    const uint32_t *F = in->faces + 3 * f;
    if (uf_find(uf, F[0]) != best)
      continue;
    for (int k = 0; k < 3; k++) {
      uint32_t v = F[k];
      if (map[v] == PM_NONE) {
        uint32_t i = map[v] = w->nv++;
        memcpy(w->pos + 3 * (size_t)i, in->positions + 3 * (size_t)v, 3 * sizeof(double));
        if (w->normals)
          memcpy(w->normals + 3 * (size_t)i, in->normals + 3 * (size_t)v, 12);
        if (w->colors)
          memcpy(w->colors + 3 * (size_t)i, in->colors + 3 * (size_t)v, 12);
        w->src[i] = v;
      }
      w->faces[3 * (size_t)w->nf + k] = map[v];
    }
    w->nf++;
  }
  r->vertices = w->nv;
  r->faces = w->nf;
  /* Zero-area faces, relative to the component's bounding box. */
  {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (uint32_t v = 0; v < w->nv; v++)
      for (int k = 0; k < 3; k++) {
        lo[k] = fmin(lo[k], w->pos[3 * (size_t)v + k]);
        hi[k] = fmax(hi[k], w->pos[3 * (size_t)v + k]);
      }
    double d2 = 0;
    for (int k = 0; k < 3; k++)
      d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    size_t zero = 0, first = 0;
    for (uint32_t f = 0; f < w->nf; f++)
      if (tri_area(w->pos, w->faces + 3 * (size_t)f) <= 1e-12 * d2) {
        if (!zero++)
          first = f;
      }
    if (zero) {
      /* name the face by its index in the input */
      size_t seen = 0, fi = 0;
      for (size_t f = 0; f < nf; f++)
        if (uf_find(uf, in->faces[3 * f]) == best && seen++ == first) {
          fi = f;
          break;
        }
      s = gf_error_set(err, GF_ERR_INVALID, "%zu faces have zero area (the first is face %zu)",
                       zero, fi);
      goto done;
    }
  }
  {
    pm_link_issues iss;
    s = pm_mesh_link(w, &iss, err);
    if (s)
      goto done;
    /* An edge two faces use in one direction also breaks the vertex fans
     * around it: report the winding first, the vertex count would be moot. */
    if (iss.inconsistent_edges && !iss.nonmanifold_edges) {
      s = gf_error_set(err, GF_ERR_INVALID,
                       "faces are wound inconsistently across %zu edges (the first joins "
                       "vertices %u and %u): orient them consistently",
                       iss.inconsistent_edges, w->src[iss.edge_a], w->src[iss.edge_b]);
      goto done;
    }
    if (iss.nonmanifold_edges || iss.nonmanifold_vertices) {
      char what[256] = "";
      if (iss.nonmanifold_edges)
        snprintf(what, sizeof what, "%zu non-manifold edges (the first joins vertices %u and %u)",
                 iss.nonmanifold_edges, w->src[iss.edge_a], w->src[iss.edge_b]);
      if (iss.nonmanifold_vertices) {
        size_t l = strlen(what);
        snprintf(what + l, sizeof what - l, "%s%zu non-manifold vertices (the first is vertex %u)",
                 l ? ", " : "", iss.nonmanifold_vertices, w->src[iss.bad_vertex]);
      }
      s = gf_error_set(err, GF_ERR_INVALID, "not manifold: %s", what);
      goto done;
    }
    if (iss.inconsistent_edges) {
      s = gf_error_set(err, GF_ERR_INVALID,
                       "faces are wound inconsistently across %zu edges (the first joins "
                       "vertices %u and %u): orient them consistently",
                       iss.inconsistent_edges, w->src[iss.edge_a], w->src[iss.edge_b]);
      goto done;
    }
  }
  goto done;
nomem:
  s = gf_error_set(err, GF_ERR_NOMEM, "out of memory checking %zu faces", nf);
done:
  free(uf);
  free(fsize);
  free(ffirst);
  free(map);
  return s;
}

/* ---- The pipeline ------------------------------------------------------------ */

static void progress(const gf_param_options *o, double f) {
  if (o->progress)
    o->progress(o->progress_user, f);
}

/* One cut laid out: the disk, its border on the square, the fixed uv. */
typedef struct stage {
  pm_disk d;
  pm_layout lay;
  uint8_t *fixed;
  double *raw; /* solver output (border exact) */
  double *uv;  /* rounded */
  size_t splits;
  pm_stretch_ctx *ctx; /* the disk's system, kept for the stretch map */
} stage;

static void stage_free(stage *st) {
  pm_stretch_free(st->ctx);
  pm_disk_free(&st->d);
  pm_layout_free(&st->lay);
  free(st->fixed);
  free(st->raw);
  free(st->uv);
  memset(st, 0, sizeof *st);
}

static gf_status stage_build(const pm_mesh *w, const pm_edges *e, const pm_cut *cut,
                             const pm_layout_options *lo, stage *st, gf_error *err) {
  memset(st, 0, sizeof *st);
  gf_status s = pm_disk_build(w, e, cut, &st->d, err);
  if (!s)
    s = pm_layout_border(w, &st->d, lo, &st->lay, err);
  if (!s)
    s = pm_split_dividing_edges(&st->d, &st->lay, &st->splits, err);
  if (s) {
    stage_free(st);
    return s;
  }
  size_t nv = st->d.mesh.nv;
  st->fixed = calloc(nv + 1, 1);
  st->uv = calloc(2 * (nv + 1), sizeof *st->uv);
  st->raw = calloc(2 * (nv + 1), sizeof *st->raw);
  if (!st->fixed || !st->uv || !st->raw) {
    stage_free(st);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  }
  for (uint32_t i = 0; i < st->d.border_count; i++) {
    int64_t q[2];
    pm_sigma_to_uv(st->lay.sigma[i], q);
    uint32_t v = st->d.bvert[i];
    st->fixed[v] = 1;
    st->raw[2 * (size_t)v] = (double)q[0] / (double)PM_UV_ONE;
    st->raw[2 * (size_t)v + 1] = (double)q[1] / (double)PM_UV_ONE;
  }
  memcpy(st->uv, st->raw, 2 * nv * sizeof *st->uv);
  return GF_OK;
}

/* L2 stretch of a map (normalized), and the interior work vertex of the face
 * with the largest stretch (PM_NONE when every such face is on the border). */
static double map_stretch(const stage *st, const double *uv, uint32_t *worst) {
  const pm_mesh *m = &st->d.mesh;
  double a3 = 0, auv = 0, l2 = 0, best = -1;
  *worst = PM_NONE;
  for (uint32_t f = 0; f < m->nf; f++) {
    const uint32_t *F = m->faces + 3 * (size_t)f;
    const double *p0 = m->pos + 3 * (size_t)F[0], *p1 = m->pos + 3 * (size_t)F[1],
                 *p2 = m->pos + 3 * (size_t)F[2];
    double big, small;
    double area = pm_triangle_stretch(p0, p1, p2, uv + 2 * (size_t)F[0], uv + 2 * (size_t)F[1],
                                      uv + 2 * (size_t)F[2], &big, &small);
    double A3 = tri_area(m->pos, F);
    if (!(area > 0))
      big = small = 1e30;
    a3 += A3;
    auv += fabs(area);
    l2 += A3 * 0.5 * (big * big + small * small);
    if (big > best) {
      for (int k = 0; k < 3; k++) {
        uint32_t v = F[k];
        if (!st->lay.on_border[v] && st->d.work_vertex[v] != PM_NONE) {
          best = big;
          *worst = st->d.work_vertex[v];
          break;
        }
      }
    }
  }
  return a3 > 0 ? sqrt(l2 / a3) * sqrt(auv / a3) : INFINITY;
}

/* The stretch map of a stage, seeded by its harmonic map, rounded and
 * measured: the work a second thread can do while cut augmentation goes on. */
typedef struct final_job {
  stage *st;
  int iterations;
  int iterations_run;
  gf_status status;
  gf_error err;
  size_t bad;
  double l2;
} final_job;

static void *final_stretch(void *arg) {
  final_job *j = arg;
  stage *st = j->st;
  j->status = pm_stretch_map(&st->d.mesh, st->fixed, j->iterations, 1, st->raw, &j->iterations_run,
                             &st->ctx, &j->err);
  if (j->status == GF_OK) {
    uint32_t worst;
    j->bad = round_and_repair(&st->d.mesh, st->fixed, st->raw, st->uv);
    j->l2 = map_stretch(st, st->uv, &worst);
  }
  return NULL;
}

gf_status gf_param_run(const gf_mesh *in, const gf_param_options *options, gf_mesh **out,
                       uint32_t **source_vertex, gf_param_report *report, gf_error *err) {
  double t0 = now(), t;
  gf_param_options o;
  gf_param_report rep;
  memset(&o, 0, sizeof o);
  memset(&rep, 0, sizeof rep);
  if (options)
    o = *options;
  if (out)
    *out = NULL;
  if (source_vertex)
    *source_vertex = NULL;
  if (!in || !out)
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_param_run: NULL argument");
  if ((unsigned)o.method >= GF_PARAM_METHOD_COUNT)
    return gf_error_set(err, GF_ERR_ARGUMENT, "unknown parameterization method %d", o.method);
  if (o.seam_grid && (o.seam_grid < 4 || o.seam_grid > 1024 || (o.seam_grid & (o.seam_grid - 1))))
    return gf_error_set(err, GF_ERR_ARGUMENT,
                        "seam grid %u is not a power of two between 4 and 1024", o.seam_grid);
  if ((unsigned)o.corner_rule > GF_PARAM_CORNERS_SALIENT)
    return gf_error_set(err, GF_ERR_ARGUMENT, "unknown corner rule %d", o.corner_rule);
  if (o.iterations < 0 || o.iterations > 1000)
    return gf_error_set(err, GF_ERR_ARGUMENT, "iterations %d is not in [0, 1000]", o.iterations);
  if (o.augment > 1000)
    return gf_error_set(err, GF_ERR_ARGUMENT, "augment %d is not at most 1000", o.augment);
  if (o.method == GF_PARAM_METHOD_DEFAULT)
    o.method = GF_PARAM_STRETCH;
  rep.method = rep.method_used = o.method;
  rep.input_vertices = in->vertex_count;
  rep.input_faces = in->face_count;

  pm_mesh w = {0};
  pm_edges e = {0};
  pm_cut cut = {0};
  stage st = {0};
  gf_mesh *res = NULL;
  gf_param_border *border = NULL;
  int seeded = 0;  /* st.raw holds the harmonic map of st */
  int solved = 0;  /* st.raw and st.uv hold the final stretch map */
  stage alt = {0}; /* the unaugmented cut, competing (see below) */
  pm_cut alt_cut = {0};
  int have_alt = 0, alt_running = 0;
  final_job job;
  pthread_t thread;
  memset(&job, 0, sizeof job);
  gf_status s = prepare(in, &o, &w, &rep, err);
  if (s)
    goto fail;

  /* Topology of the component. */
  s = pm_edges_build(&w, &e, err);
  if (s)
    goto fail;
  size_t loops = pm_boundary_loops(&w);
  long chi = (long)w.nv - (long)e.count + (long)w.nf;
  long twice_g = 2 - chi - (long)loops;
  if (twice_g < 0 || twice_g % 2) {
    s = gf_error_set(err, GF_ERR_INTERNAL, "Euler characteristic %ld with %zu boundary loops", chi,
                     loops);
    goto fail;
  }
  rep.euler = chi;
  rep.genus = twice_g / 2;
  rep.boundary_loops = loops;
  /* A disk needs four border vertices for the corners. */
  while (rep.genus == 0 && loops == 1) {
    size_t nb = 0;
    uint32_t longest = PM_NONE;
    for (uint32_t i = 0; i < e.count; i++)
      if (w.twin[e.edge_h[i]] < 0) {
        nb++;
        if (longest == PM_NONE || e.length[i] > e.length[longest])
          longest = i;
      }
    if (nb >= 4)
      break;
    s = pm_split_work_edge(&w, &e, longest, err);
    if (s)
      goto fail;
  }
  t = now();
  rep.seconds_prepare = t - t0;
  progress(&o, 0.1);

  s = pm_cut_choose(&w, &e, rep.genus, loops, &cut, err);
  if (s)
    goto fail;
  double bbox_diag = 0;
  {
    double lo[3], hi[3], d2 = 0;
    for (int k = 0; k < 3; k++)
      lo[k] = INFINITY, hi[k] = -INFINITY;
    for (uint32_t v = 0; v < w.nv; v++)
      for (int k = 0; k < 3; k++) {
        lo[k] = fmin(lo[k], w.pos[3 * (size_t)v + k]);
        hi[k] = fmax(hi[k], w.pos[3 * (size_t)v + k]);
      }
    for (int k = 0; k < 3; k++)
      d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    bbox_diag = sqrt(d2);
  }
  pm_layout_options lo;
  memset(&lo, 0, sizeof lo);
  lo.rule = o.corner_rule;
  lo.grid = o.seam_grid;
  lo.path_start = cut.path_start;
  if (o.fixed_corners) {
    if (cut.cut_edges) {
      s = gf_error_set(err, GF_ERR_ARGUMENT,
                       "fixed corners apply to disks only; this mesh is cut (genus %ld, %zu "
                       "boundary loops)",
                       rep.genus, loops);
      goto fail;
    }
    lo.fixed = 1;
    for (int k = 0; k < 4; k++) {
      lo.fixed_work[k] = PM_NONE;
      for (uint32_t v = 0; v < w.nv; v++)
        if (w.src[v] == o.corner_vertices[k])
          lo.fixed_work[k] = v;
      if (lo.fixed_work[k] == PM_NONE) {
        s = gf_error_set(err, GF_ERR_ARGUMENT, "corner vertex %u is not in the mesh",
                         o.corner_vertices[k]);
        goto fail;
      }
    }
  }
  s = stage_build(&w, &e, &cut, &lo, &st, err);
  if (s) {
    if (s == GF_ERR_ARGUMENT)
      gf_error_prefix(err, "fixed corners");
    goto fail;
  }
  double t1 = now();
  rep.seconds_cut = t1 - t;
  progress(&o, 0.2);

  /* Cut augmentation: evaluate the harmonic map (one solve of clamped
   * cotangent weights), cut towards its most compressed point, keep the cut
   * while the L2 stretch improves, or while the map would not survive
   * rounding. The harmonic map's gain does not always survive the stretch
   * minimization that follows, so with the stretch method the unaugmented
   * cut stays a candidate: its stretch map is computed too (on a second
   * thread while the trials run, when threads allow) and the final map with
   * the lower L2 stretch wins. Both are always computed, so the result does
   * not depend on the thread count. */
  int max_aug = o.augment < 0 ? 0 : o.augment ? o.augment : PM_DEFAULT_AUGMENT;
  if (!o.fixed_corners && max_aug > 0) {
    int it;
    s = pm_stretch_map(&st.d.mesh, st.fixed, 1, 0, st.raw, &it, &st.ctx, err);
    if (s)
      goto fail;
    seeded = 1;
    uint32_t worst;
    double l2 = map_stretch(&st, st.raw, &worst);
    size_t bad = round_and_repair(&st.d.mesh, st.fixed, st.raw, st.uv);
    if (!bad && l2 < PM_AUGMENT_NEEDED)
      worst = PM_NONE; /* nothing compressed to open */
    if (worst != PM_NONE && o.method == GF_PARAM_STRETCH) {
      alt = st; /* st stays a view of alt until a trial is accepted */
      pm_stretch_rebind(alt.ctx, &alt.d.mesh);
      memset(&st, 0, sizeof st);
      alt_cut = cut;
      alt_cut.cut = malloc(e.count ? e.count : 1);
      if (!alt_cut.cut)
        goto nomem;
      memcpy(alt_cut.cut, cut.cut, e.count);
      have_alt = 1;
      job.st = &alt;
      job.iterations = o.iterations;
      if (o.threads != 1 && !pthread_create(&thread, NULL, final_stretch, &job))
        alt_running = 1;
    }
    for (int a = 0; a < max_aug && worst != PM_NONE; a++) {
      pm_cut trial = cut;
      trial.cut = malloc(e.count ? e.count : 1);
      if (!trial.cut)
        goto nomem;
      memcpy(trial.cut, cut.cut, e.count);
      s = pm_cut_augment(&w, &e, &trial, worst, err);
      stage ns;
      pm_layout_options lo2 = lo;
      lo2.path_start = PM_NONE;
      if (!s)
        s = stage_build(&w, &e, &trial, &lo2, &ns, err);
      if (!s)
        s = pm_stretch_map(&ns.d.mesh, ns.fixed, 1, 0, ns.raw, &it, &ns.ctx, err);
      if (s) {
        pm_cut_free(&trial);
        if (s == GF_ERR_NOMEM)
          goto fail;
        s = GF_OK;
        break; /* keep the last good cut */
      }
      uint32_t nworst;
      double nl2 = map_stretch(&ns, ns.raw, &nworst);
      size_t nbad = round_and_repair(&ns.d.mesh, ns.fixed, ns.raw, ns.uv);
      int better = nbad < bad || (nbad == bad && nl2 < l2 * (1 - PM_AUGMENT_GAIN));
      if (!better) {
        pm_cut_free(&trial);
        stage_free(&ns);
        break;
      }
      pm_cut_free(&cut);
      cut = trial;
      stage_free(&st); /* empty while st is alt's view */
      st = ns;
      pm_stretch_rebind(st.ctx, &st.d.mesh);
      lo = lo2;
      l2 = nl2;
      bad = nbad;
      worst = nworst;
      rep.augmentations++;
    }
  }
  double t_alt = now(), alt_s = 0;
  if (have_alt) {
    if (alt_running)
      pthread_join(thread, NULL);
    else
      final_stretch(&job);
    alt_running = 0;
    if (job.status == GF_ERR_NOMEM) {
      s = gf_error_set(err, GF_ERR_NOMEM, "%s", job.err.message);
      goto fail;
    }
    int alt_ok = job.status == GF_OK && job.bad == 0;
    if (rep.augmentations) {
      /* The augmented cut's stretch map, here; the better of the two wins. */
      final_job mine;
      memset(&mine, 0, sizeof mine);
      mine.st = &st;
      mine.iterations = o.iterations;
      final_stretch(&mine);
      if (mine.status == GF_ERR_NOMEM) {
        s = gf_error_set(err, GF_ERR_NOMEM, "%s", mine.err.message);
        goto fail;
      }
      int mine_ok = mine.status == GF_OK && mine.bad == 0;
      if (alt_ok && (!mine_ok || job.l2 <= mine.l2)) {
        stage_free(&st);
        st = alt;
        pm_stretch_rebind(st.ctx, &st.d.mesh);
        memset(&alt, 0, sizeof alt);
        pm_cut_free(&cut);
        cut = alt_cut;
        memset(&alt_cut, 0, sizeof alt_cut);
        rep.augmentations = 0;
        rep.iterations = job.iterations_run;
        solved = 1;
      } else if (mine_ok) {
        rep.iterations = mine.iterations_run;
        solved = 1;
      } else {
        seeded = 0; /* raw no longer holds the harmonic map: solve afresh */
      }
    } else {
      st = alt; /* no trial was accepted: the unaugmented cut it is */
      pm_stretch_rebind(st.ctx, &st.d.mesh);
      memset(&alt, 0, sizeof alt);
      if (alt_ok) {
        rep.iterations = job.iterations_run;
        solved = 1;
      } else {
        seeded = 0;
      }
    }
    stage_free(&alt);
    pm_cut_free(&alt_cut);
    alt_s = now() - t_alt; /* the final stretch maps: counted as solving */
  }
  rep.cut_edges = cut.cut_edges;
  rep.cut_length = cut.cut_length;
  rep.cut_length_relative = bbox_diag > 0 ? cut.cut_length / bbox_diag : 0;
  rep.seam_grid = st.lay.grid;
  rep.seam_pairs = st.lay.seam_pairs;
  for (uint32_t v = 0; v < w.nv; v++) /* splits of the work mesh (tiny meshes) */
    if (w.src[v] == PM_NONE)
      rep.split_edges++;
  rep.split_edges += st.splits;
  size_t nv = st.d.mesh.nv;
  double t2 = now();
  rep.seconds_layout = t2 - t1 - alt_s;
  progress(&o, 0.3);

  /* Solve; fall back to bijective maps when the result flips. */
  /* Every fallback is bijective by construction (positive weights onto a
   * convex border); stretch minimization also undoes the extreme compression
   * that can make a bijective map flat once rounded to the grid. */
  gf_param_method chain[4];
  int tries = 0;
  chain[tries++] = o.method;
  if (!o.no_fallback) {
    const gf_param_method order[3] = {GF_PARAM_MEAN_VALUE, GF_PARAM_STRETCH, GF_PARAM_TUTTE};
    for (int k = 0; k < 3; k++)
      if (order[k] != o.method)
        chain[tries++] = order[k];
  }
  size_t bad = 0;
  double solve_s = alt_s, check_s = 0;
  for (int i = 0; i < tries; i++) {
    double ts = now();
    if (i == 0 && solved) {
      bad = 0; /* the stretch map of the winning cut, rounded and checked */
      rep.method_used = chain[0];
      break;
    }
    s = pm_solve(&st.d.mesh, st.fixed, chain[i], o.iterations, i == 0 && seeded, st.raw,
                 &rep.iterations, &st.ctx, err);
    double tc = now();
    solve_s += tc - ts;
    if (s && i + 1 < tries && s == GF_ERR_NUMERIC) {
      bad = st.d.mesh.nf; /* a failed solve counts as every triangle bad */
    } else if (s) {
      goto fail;
    } else {
      bad = round_and_repair(&st.d.mesh, st.fixed, st.raw, st.uv);
    }
    check_s += now() - tc;
    if (i == 0)
      rep.method_flips = bad;
    rep.method_used = chain[i];
    if (!bad)
      break;
  }
  rep.fallback = rep.method_used != rep.method;
  if (!rep.fallback)
    rep.method_flips = 0;
  if (bad) {
    s = gf_error_set(err, GF_ERR_NUMERIC, "%zu uv triangles are flipped or flat after the %s map%s",
                     bad, gf_param_method_name(rep.method_used),
                     o.no_fallback ? " (fallback disabled)" : "");
    goto fail;
  }
  rep.seconds_solve = solve_s;
  progress(&o, 0.9);

  /* The output mesh. */
  double t3 = now();
  const pm_mesh *dm = &st.d.mesh;
  unsigned attr =
      GF_MESH_UV | (dm->normals ? GF_MESH_NORMAL : 0) | (dm->colors ? GF_MESH_COLOR : 0);
  s = gf_mesh_create(nv, dm->nf, attr, &res, err);
  if (s)
    goto fail;
  memcpy(res->positions, dm->pos, 3 * nv * sizeof(double));
  memcpy(res->uv, st.uv, 2 * nv * sizeof(double));
  memcpy(res->faces, dm->faces, 3 * (size_t)dm->nf * sizeof(uint32_t));
  if (res->normals)
    memcpy(res->normals, dm->normals, 3 * nv * sizeof(float));
  if (res->colors)
    memcpy(res->colors, dm->colors, 3 * nv * sizeof(float));
  rep.output_vertices = nv;
  rep.output_faces = dm->nf;
  /* Self-check: the seam contract reads back as laid out. */
  s = gf_param_border_find(res, &border, err);
  if (s) {
    if (s == GF_ERR_INVALID)
      gf_error_prefix(err, "the output's border cannot be read back (do distinct input vertices "
                           "share a position on the cut? weld them first)");
    goto fail;
  }
  if (border->seam_count != st.lay.seam_pairs || !border->mirrored || st.lay.grid % border->grid) {
    s = gf_error_set(err, GF_ERR_INTERNAL,
                     "seam self-check failed: %zu seams read back of %zu laid out, mirrored %d, "
                     "grid %u of %u",
                     border->seam_count, st.lay.seam_pairs, border->mirrored, border->grid,
                     st.lay.grid);
    goto fail;
  }
  gf_param_measure(res, &rep.quality, NULL);
  if (rep.quality.flipped_triangles || rep.quality.degenerate_triangles ||
      !rep.quality.uv_in_unit_square) {
    s = gf_error_set(err, GF_ERR_INTERNAL, "output check failed: %zu flipped, %zu flat",
                     rep.quality.flipped_triangles, rep.quality.degenerate_triangles);
    goto fail;
  }
  if (source_vertex) {
    *source_vertex = malloc((nv + 1) * sizeof **source_vertex);
    if (!*source_vertex)
      goto nomem;
    memcpy(*source_vertex, dm->src, nv * sizeof **source_vertex);
  }
  rep.seconds_check = check_s + (now() - t3);
  progress(&o, 1.0);
  *out = res;
  res = NULL;
  goto done;
nomem:
  s = gf_error_set(err, GF_ERR_NOMEM, "out of memory parameterizing %zu faces", in->face_count);
fail:
  if (source_vertex && *source_vertex) {
    free(*source_vertex);
    *source_vertex = NULL;
  }
done:
  if (alt_running)
    pthread_join(thread, NULL);
  stage_free(&alt);
  pm_cut_free(&alt_cut);
  rep.seconds = now() - t0;
  if (report)
    *report = rep;
  gf_mesh_free(res);
  gf_param_border_free(border);
  pm_mesh_free(&w);
  pm_edges_free(&e);
  pm_cut_free(&cut);
  stage_free(&st);
  return s;
}
