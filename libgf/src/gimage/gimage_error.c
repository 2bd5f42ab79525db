/* How far a geometry image's surface is from its source mesh: two-sided
 * Hausdorff and RMS distances in the manner of Metro (Cignoni, Rocchini and
 * Scopigno 1998), and the PSNR that Gu, Gortler and Hoppe 2002 report
 * (20 log10(peak / d), peak the bounding-box diagonal, d the RMS distance).
 *
 * Both directions sample one surface and ask a closest-point BVH on the
 * other (gimage_bvh.c):
 * - image to mesh: the pixels lie on the mesh already, so the distance lives
 *   inside the image's triangles. Every edge midpoint is sampled: the RMS
 *   integral then follows the edge-midpoint rule, exact for a quadratic
 *   squared distance.
 * - mesh to image: every vertex, and each face split into k^2 sub-triangles
 *   of about the image's pixel spacing (k <= 32), at their centroids (RMS by
 *   the centroid rule).
 * Work is cut into fixed items whose partial sums are added in item order,
 * so the result does not depend on the thread count. */
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "gf/gimage.h"
#include "gf/parallel.h"
#include "gimage_internal.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#define MAX_SUBDIVISION 32
#define FACES_PER_ITEM 256
#define VERTICES_PER_ITEM 4096

typedef struct partial {
  double sum_w_d2, sum_w; /* RMS numerator and the area it covers */
  double max_d2;
  double sum_angle_area, max_angle;
  size_t samples;
} partial;

typedef struct error_ctx {
  const gf_gimage *img;
  const gf_mesh *mesh;
  const double *ipos;    /* image positions, double */
  const double *fnormal; /* unit normal per mesh face (0 for degenerate ones) */
  gimage_bvh mesh_bvh, img_bvh;
  size_t n;
  double spacing; /* mean pixel spacing on the surface */
  size_t face_items, vertex_items;
  partial *img_part, *mesh_part;
  /* progress, reported by worker 0 (the calling thread) */
  atomic_size_t done;
  size_t total;
  gf_progress_fn progress;
  void *progress_user;
} error_ctx;

static void sub3(const double *a, const double *b, double *o) {
  o[0] = a[0] - b[0], o[1] = a[1] - b[1], o[2] = a[2] - b[2];
}

static double norm3(const double *a) {
  return sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
}

/* Area and unit normal of triangle (a, b, c); the normal is 0 when
 * degenerate. The area is gf_tri_area()'s, bit for bit. */
static double tri_area(const double *a, const double *b, const double *c, double nrm[3]) {
  gf_tri_cross(a, b, c, nrm);
  double l = norm3(nrm);
  if (l > 0)
    for (int k = 0; k < 3; k++)
      nrm[k] /= l;
  else
    nrm[0] = nrm[1] = nrm[2] = 0;
  return 0.5 * l;
}

static void note_progress(error_ctx *c, unsigned worker) {
  size_t d = atomic_fetch_add(&c->done, 1) + 1;
  if (c->progress && worker == 0)
    c->progress(c->progress_user, (double)d / (double)c->total);
}

static double query(const gimage_bvh *bvh, const double p[3], gimage_hit *hit) {
  gimage_bvh_closest(bvh, p, INFINITY, hit);
  return hit->d2;
}

static void add_sample(partial *acc, double w, double d2) {
  acc->sum_w_d2 += w * d2;
  if (d2 > acc->max_d2)
    acc->max_d2 = d2;
  acc->samples++;
}

/* Row y of the image: its horizontal edges and, for y < n-1, the vertical
 * edges going down from it and the diagonals of its quads. Each edge
 * midpoint carries a third of the area of the triangles beside it. */
static void image_row(void *ctx, size_t y, unsigned worker) {
  error_ctx *c = ctx;
  size_t n = c->n;
  const double *P = c->ipos;
#define PIX(x, yy) (P + 3 * ((size_t)(yy)*n + (size_t)(x)))
  partial acc = {0};
  gimage_hit hit;
  hit.tri = UINT32_MAX;
  double nrm[3], m[3];
  for (size_t x = 0; x + 1 < n; x++) {
    /* horizontal edge (x,y)-(x+1,y): quad (x,y-1)'s second triangle above,
     * quad (x,y)'s first below */
    double w = 0;
    if (y > 0)
      w += tri_area(PIX(x, y - 1), PIX(x + 1, y), PIX(x, y), nrm);
    if (y + 1 < n)
      w += tri_area(PIX(x, y), PIX(x + 1, y), PIX(x + 1, y + 1), nrm);
    for (int k = 0; k < 3; k++)
      m[k] = 0.5 * (PIX(x, y)[k] + PIX(x + 1, y)[k]);
    add_sample(&acc, w / 3, query(&c->mesh_bvh, m, &hit));
  }
  if (y + 1 < n) {
    hit.tri = UINT32_MAX;
    for (size_t x = 0; x < n; x++) {
      /* vertical edge (x,y)-(x,y+1): quad (x-1,y)'s first triangle, quad
       * (x,y)'s second */
      double w = 0;
      if (x > 0)
        w += tri_area(PIX(x - 1, y), PIX(x, y), PIX(x, y + 1), nrm);
      if (x + 1 < n)
        w += tri_area(PIX(x, y), PIX(x + 1, y + 1), PIX(x, y + 1), nrm);
      for (int k = 0; k < 3; k++)
        m[k] = 0.5 * (PIX(x, y)[k] + PIX(x, y + 1)[k]);
      add_sample(&acc, w / 3, query(&c->mesh_bvh, m, &hit));
    }
    hit.tri = UINT32_MAX;
    for (size_t x = 0; x + 1 < n; x++) {
      const double *p00 = PIX(x, y), *p10 = PIX(x + 1, y), *p11 = PIX(x + 1, y + 1),
                   *p01 = PIX(x, y + 1);
      double n1[3], n2[3];
      double a1 = tri_area(p00, p10, p11, n1), a2 = tri_area(p00, p11, p01, n2);
      for (int k = 0; k < 3; k++)
        m[k] = 0.5 * (p00[k] + p11[k]);
      add_sample(&acc, (a1 + a2) / 3, query(&c->mesh_bvh, m, &hit));
      acc.sum_w += a1 + a2;
      /* Normal error: both triangles against the face nearest their shared
       * diagonal's midpoint. */
      if (hit.tri == UINT32_MAX)
        continue;
      const double *fn = c->fnormal + 3 * (size_t)hit.tri;
      if (fn[0] == 0 && fn[1] == 0 && fn[2] == 0)
        continue;
      const double *tn[2] = {n1, n2};
      double ta[2] = {a1, a2};
      for (int t = 0; t < 2; t++) {
        if (!(ta[t] > 0))
          continue;
        double dot = tn[t][0] * fn[0] + tn[t][1] * fn[1] + tn[t][2] * fn[2];
        if (dot > 1)
          dot = 1;
        if (dot < -1)
          dot = -1;
        double ang = acos(dot) * (180 / M_PI);
        acc.sum_angle_area += ang * ta[t];
        if (ang > acc.max_angle)
          acc.max_angle = ang;
      }
    }
  }
#undef PIX
  c->img_part[y] = acc;
  note_progress(c, worker);
}

static void mesh_item(void *ctx, size_t item, unsigned worker) {
  error_ctx *c = ctx;
  const gf_mesh *m = c->mesh;
  partial acc = {0};
  gimage_hit hit;
  hit.tri = UINT32_MAX;
  if (item >= c->face_items) {
    size_t v0 = (item - c->face_items) * VERTICES_PER_ITEM;
    size_t v1 = v0 + VERTICES_PER_ITEM;
    if (v1 > m->vertex_count)
      v1 = m->vertex_count;
    for (size_t v = v0; v < v1; v++)
      add_sample(&acc, 0, query(&c->img_bvh, m->positions + 3 * v, &hit));
    c->mesh_part[item] = acc;
    note_progress(c, worker);
    return;
  }
  size_t f0 = item * FACES_PER_ITEM, f1 = f0 + FACES_PER_ITEM;
  if (f1 > m->face_count)
    f1 = m->face_count;
  for (size_t f = f0; f < f1; f++) {
    const uint32_t *v = m->faces + 3 * f;
    const double *a = m->positions + 3 * (size_t)v[0], *b = m->positions + 3 * (size_t)v[1],
                 *cc = m->positions + 3 * (size_t)v[2];
    double nrm[3], e1[3], e2[3], e3[3];
    double area = tri_area(a, b, cc, nrm);
    sub3(b, a, e1);
    sub3(cc, a, e2);
    sub3(cc, b, e3);
    /* About one sample per pixel's worth of area: k^2 sub-triangles with
     * legs near the pixel spacing (and slivers cut along their length). */
    double lmax = fmax(norm3(e1), fmax(norm3(e2), norm3(e3)));
    double size = fmax(sqrt(2 * area), 0.5 * lmax);
    int k = c->spacing > 0 ? (int)floor(size / c->spacing + 0.5) : 1;
    if (k < 1)
      k = 1;
    if (k > MAX_SUBDIVISION)
      k = MAX_SUBDIVISION;
    double inv = 1.0 / k, w = area / ((double)k * k);
    for (int i = 0; i < k; i++)
      for (int j = 0; i + j < k; j++)
        for (int down = 0; down < 2; down++) {
          /* the upward sub-triangle at (i, j) and the downward one beside it */
          if (down && i + j > k - 2)
            continue;
          double s = (i + (down ? 2.0 : 1.0) / 3) * inv, t = (j + (down ? 2.0 : 1.0) / 3) * inv;
          double p[3];
          for (int q = 0; q < 3; q++)
            p[q] = a[q] + s * e1[q] + t * e2[q];
          add_sample(&acc, w, query(&c->img_bvh, p, &hit));
        }
    acc.sum_w += area;
  }
  c->mesh_part[item] = acc;
  note_progress(c, worker);
}

/* The two closest-point trees: worker 0 builds the mesh's, worker 1 the
 * image's (quick, along its grid). */
typedef struct trees_job {
  error_ctx *c;
  const uint32_t *image_faces;
  gf_status status[2];
} trees_job;

static void build_tree(void *ctx, unsigned worker) {
  trees_job *j = ctx;
  error_ctx *c = j->c;
  if (worker == 0)
    j->status[0] =
        gimage_bvh_build(&c->mesh_bvh, c->mesh->positions, c->mesh->faces, c->mesh->face_count);
  else
    j->status[1] = gimage_bvh_build_grid(&c->img_bvh, c->ipos, j->image_faces, c->n);
}

/* What the measurement relies on; *diag receives the mesh's bounding-box
 * diagonal (the unit of every distance). */
static gf_status check_inputs(const gf_gimage *img, const gf_mesh *mesh, double *diag,
                              gf_error *err) {
  if (!img || !mesh || img->size < GF_GIMAGE_MIN_SIZE)
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_gimage_measure_error: no image or mesh");
  if (img->size > GF_GIMAGE_MAX_MEASURED_SIZE)
    return gf_error_set(
        err, GF_ERR_LIMIT, "measuring the error of a %u x %u image is limited to %d x %d (memory)",
        img->size, img->size, GF_GIMAGE_MAX_MEASURED_SIZE, GF_GIMAGE_MAX_MEASURED_SIZE);
  if (mesh->face_count == 0 || mesh->face_count >= UINT32_MAX)
    return gf_error_set(err, GF_ERR_INVALID, "the mesh has %zu faces", mesh->face_count);
  for (size_t i = 0; i < 3 * mesh->face_count; i++)
    if (mesh->faces[i] >= mesh->vertex_count)
      return gf_error_set(err, GF_ERR_INVALID, "face %zu names a vertex out of range", i / 3);
  for (size_t i = 0; i < 3 * mesh->vertex_count; i++)
    if (!isfinite(mesh->positions[i]))
      return gf_error_set(err, GF_ERR_INVALID, "vertex %zu has a NaN or infinite position", i / 3);
  double lo[3], hi[3];
  gf_mesh_bounds(mesh, lo, hi);
  double dv[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  *diag = norm3(dv);
  if (!(*diag > 0))
    return gf_error_set(err, GF_ERR_INVALID, "the mesh's bounding box is a point");
  return GF_OK;
}

gf_status gf_gimage_measure_error(const gf_gimage *img, const gf_mesh *mesh,
                                  const gf_gimage_error_options *options, gf_gimage_error_report *st,
                                  gf_error *err) {
  memset(st, 0, sizeof *st);
  gf_gimage_error_options opt = {0};
  if (options)
    opt = *options;
  double diag = 0;
  gf_status s = check_inputs(img, mesh, &diag, err);
  if (s)
    return s;

  size_t n = img->size, np = n * n, nt = 2 * (n - 1) * (n - 1);
  error_ctx c;
  memset(&c, 0, sizeof c);
  c.img = img;
  c.mesh = mesh;
  c.n = n;
  double *ipos = malloc(3 * np * sizeof *ipos);
  uint32_t *ifaces = malloc(3 * nt * sizeof *ifaces);
  double *fnormal = malloc(3 * mesh->face_count * sizeof *fnormal);
  c.face_items = (mesh->face_count + FACES_PER_ITEM - 1) / FACES_PER_ITEM;
  c.vertex_items = (mesh->vertex_count + VERTICES_PER_ITEM - 1) / VERTICES_PER_ITEM;
  c.img_part = calloc(n, sizeof *c.img_part);
  c.mesh_part = calloc(c.face_items + c.vertex_items + 1, sizeof *c.mesh_part);
  if (!ipos || !ifaces || !fnormal || !c.img_part || !c.mesh_part) {
    s = gf_error_set(err, GF_ERR_NOMEM, "out of memory measuring a %zux%zu image", n, n);
    goto done;
  }
  /* The mesh is in object coordinates, the image's floats relative to its
   * origin. */
  for (size_t i = 0; i < 3 * np; i++)
    ipos[i] = img->origin[i % 3] + img->positions[i];
  size_t t = 0;
  for (size_t y = 0; y + 1 < n; y++)
    for (size_t x = 0; x + 1 < n; x++) {
      uint32_t p00 = (uint32_t)(y * n + x), p10 = p00 + 1, p01 = p00 + (uint32_t)n, p11 = p01 + 1;
      uint32_t q[6] = {p00, p10, p11, p00, p11, p01};
      memcpy(ifaces + 3 * t, q, sizeof q);
      t += 2;
    }
  double mesh_area = 0;
  for (size_t f = 0; f < mesh->face_count; f++) {
    const uint32_t *v = mesh->faces + 3 * f;
    mesh_area += tri_area(mesh->positions + 3 * (size_t)v[0], mesh->positions + 3 * (size_t)v[1],
                          mesh->positions + 3 * (size_t)v[2], fnormal + 3 * f);
  }
  c.ipos = ipos;
  c.fnormal = fnormal;
  c.spacing = sqrt(mesh_area) / (double)(n - 1);

  /* The two trees are independent: build them side by side. */
  unsigned workers = gf_parallel_workers(opt.threads);
  trees_job trees = {&c, ifaces, {GF_OK, GF_OK}};
  gf_parallel_run(workers > 1 ? 2 : 1, build_tree, &trees);
  if (workers == 1)
    build_tree(&trees, 1);
  if (trees.status[0] || trees.status[1]) {
    s = gf_error_set(err, GF_ERR_NOMEM, "out of memory building the closest-point trees");
    goto done;
  }
  atomic_init(&c.done, 0);
  c.total = n + c.face_items + c.vertex_items;
  c.progress = opt.progress;
  c.progress_user = opt.progress_user;
  gf_parallel_for(workers, n, image_row, &c);
  gf_parallel_for(workers, c.face_items + c.vertex_items, mesh_item, &c);

  partial a = {0}, b = {0};
  for (size_t y = 0; y < n; y++) {
    const partial *p = &c.img_part[y];
    a.sum_w_d2 += p->sum_w_d2;
    a.sum_w += p->sum_w;
    a.sum_angle_area += p->sum_angle_area;
    if (p->max_d2 > a.max_d2)
      a.max_d2 = p->max_d2;
    if (p->max_angle > a.max_angle)
      a.max_angle = p->max_angle;
    a.samples += p->samples;
  }
  for (size_t i = 0; i < c.face_items + c.vertex_items; i++) {
    const partial *p = &c.mesh_part[i];
    b.sum_w_d2 += p->sum_w_d2;
    b.sum_w += p->sum_w;
    if (p->max_d2 > b.max_d2)
      b.max_d2 = p->max_d2;
    b.samples += p->samples;
  }
  st->diagonal = diag;
  st->hausdorff_image_to_mesh = sqrt(a.max_d2) / diag;
  st->hausdorff_mesh_to_image = sqrt(b.max_d2) / diag;
  st->rms_image_to_mesh = a.sum_w > 0 ? sqrt(a.sum_w_d2 / a.sum_w) / diag : 0;
  st->rms_mesh_to_image = b.sum_w > 0 ? sqrt(b.sum_w_d2 / b.sum_w) / diag : 0;
  st->hausdorff = fmax(st->hausdorff_image_to_mesh, st->hausdorff_mesh_to_image);
  st->rms = fmax(st->rms_image_to_mesh, st->rms_mesh_to_image);
  st->psnr = st->rms > 0 ? -20 * log10(st->rms) : INFINITY;
  st->normal_error_deg = a.sum_w > 0 ? a.sum_angle_area / a.sum_w : 0;
  st->normal_error_max_deg = a.max_angle;
  st->image_samples = a.samples;
  st->mesh_samples = b.samples;
done:
  gimage_bvh_free(&c.mesh_bvh);
  gimage_bvh_free(&c.img_bvh);
  free(ipos), free(ifaces), free(fnormal), free(c.img_part), free(c.mesh_part);
  return s;
}
