/* The cut's two sides on the border of a geometry image (Gu, Gortler and
 * Hoppe 2002, section 5.1: "the two sides of a cut-path ... must be sampled
 * identically"), under the seam contract of formats/mesh-uv.md.
 *
 * The seam layout is read by param's reader (gf_param_border_read in
 * gf/param.h, the one reader of formats/mesh-uv.md): the border loop, its
 * perimeter coordinate sigma, the mated runs (the two copies of each maximal
 * cut segment, mirrored, with equal sigma length and ends on multiples of
 * 1/L) and the seam step L. The pixels each run covers and their mates come
 * from gf_param_seam_pixels_of, so the pixel at perimeter index k of one
 * copy is the same surface point as the pixel gf_param_mirror_pixel(c, k) of
 * the other, and copying one onto the other makes the two sides bitwise
 * identical. Several segments meet at the cut's nodes, so the pixels are
 * joined in a union-find and each class takes the values of its member with
 * the lowest perimeter index. */
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "gf/mesh.h"
#include "gf/param.h"
#include "gimage_internal.h"

/* uv that went through decimal text sit within this of the square's sides */
#define BORDER_TOLERANCE 1e-9
#define PIXEL_TOLERANCE 1e-6
#define MAX_STEP_LOG2 16

static double dist3(const double *p, const double *q) {
  double d = 0;
  for (int k = 0; k < 3; k++)
    d += (p[k] - q[k]) * (p[k] - q[k]);
  return sqrt(d);
}

/* The longest 3D edge of either run of seam sm. */
static double seam_max_edge(const gf_mesh *m, const gf_param_border *b, const gf_param_seam *sm) {
  double me = 0;
  for (size_t k = 0; k < sm->edges; k++) {
    size_t runs[2] = {sm->a_first + k, sm->b_first + k};
    for (int r = 0; r < 2; r++) {
      const double *p = m->positions + 3 * (size_t)b->vertices[runs[r] % b->count];
      const double *q = m->positions + 3 * (size_t)b->vertices[(runs[r] + 1) % b->count];
      double d = dist3(p, q);
      if (d > me)
        me = d;
    }
  }
  return me;
}

/* A mesh off the seam layout has no seam to copy: all its boundary edges
 * are open. */
static gf_status no_layout(const gf_mesh *m, gimage_seam *seam, gf_error *err) {
  gf_topology *t = NULL;
  gf_status s = gf_mesh_topology(m, &t, err);
  if (s)
    return s;
  seam->boundary_edges = seam->open_edges = t->boundary_edges;
  gf_topology_free(t);
  return GF_OK;
}

gf_status gimage_seam_analyze(const gf_mesh *m, gimage_seam *seam, gf_error *err) {
  memset(seam, 0, sizeof *seam);
  const gf_param_border_options o = {BORDER_TOLERANCE, MAX_STEP_LOG2};
  gf_error why = {0};
  gf_param_border *b = NULL;
  gf_status s = gf_param_border_read(m, &o, &b, &why);
  if (s == GF_ERR_INVALID)
    return no_layout(m, seam, err);
  if (s)
    return gf_error_set(err, s, "%s", why.message);
  seam->border = b;
  seam->boundary_edges = b->count;
  seam->open_edges = b->open_edges;
  seam->seam_step = b->seam_count ? b->seam_step : 0;
  if (!b->seam_count)
    return GF_OK;
  seam->max_edge = malloc(b->seam_count * sizeof *seam->max_edge);
  if (!seam->max_edge) {
    gimage_seam_free(seam);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory matching the seam");
  }
  for (size_t i = 0; i < b->seam_count; i++)
    seam->max_edge[i] = seam_max_edge(m, b, &b->seams[i]);
  return GF_OK;
}

void gimage_seam_free(gimage_seam *seam) {
  if (!seam)
    return;
  gf_param_border_free(seam->border);
  free(seam->max_edge);
  memset(seam, 0, sizeof *seam);
}

/* Offset in the image of border pixel k (the cycle of gimage_border_pixel). */
static size_t perimeter_pixel(long k, long n) {
  uint32_t x, y;
  gimage_border_pixel((uint32_t)n, (uint32_t)k, &x, &y);
  return (size_t)y * (size_t)n + (size_t)x;
}

gf_status gimage_seam_apply(const gimage_seam *seam, gf_gimage *img, gf_gimage_report *rep,
                            gf_error *err) {
  const gf_param_border *b = seam->border;
  size_t count = b ? b->seam_count : 0;
  rep->seam_step = seam->seam_step;
  rep->seam_segments = count;
  rep->boundary_edges = seam->boundary_edges;
  rep->open_boundary_edges = seam->open_edges;
  rep->seam_aligned = b || seam->open_edges == seam->boundary_edges;
  if (!count)
    return GF_OK;
  assert(seam->max_edge); /* gimage_seam_analyze measured every seam */
  long n = img->size, M = n - 1, P = 4 * M;
  uint32_t *parent = malloc((size_t)P * sizeof *parent);
  if (!parent)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  for (long k = 0; k < P; k++)
    parent[k] = (uint32_t)k;
  int aligned = 1;
  for (size_t i = 0; i < count; i++) {
    /* Pixel k of one copy mirrors to C - k on the other: both are pixels
     * whenever C is whole, even where the segment's ends are not (N-1 no
     * multiple of L). An end off the grid is harmless at a leaf, where the
     * copies fold onto each other, but at a node of the cut the segments
     * that meet there leave a hole around it. */
    const gf_param_seam *sm = &b->seams[i];
    gf_param_seam_pixels px;
    if (!sm->mirrored || !gf_param_seam_pixels_of(sm, (uint32_t)n, PIXEL_TOLERANCE, &px)) {
      aligned = 0;
      continue;
    }
    if (!px.nodes_on_grid)
      aligned = 0;
    long C = px.c, k0 = px.first, k1 = px.last;
    assert(k1 - k0 <= P); /* a run covers at most the whole border once */
    double gap = 0;
    for (long k = k0; k <= k1; k++) {
      size_t p = perimeter_pixel(((k % P) + P) % P, n);
      size_t q = perimeter_pixel(gf_param_mirror_pixel(C, k, P), n);
      double d = 0;
      for (int c = 0; c < 3; c++) {
        double e = (double)img->positions[3 * p + c] - img->positions[3 * q + c];
        d += e * e;
      }
      if (d > gap)
        gap = d;
    }
    gap = sqrt(gap);
    /* The two copies sample one polyline at mirrored sigma: they cannot be
     * farther apart than about an edge unless the layout breaks the contract. */
    double bound = 2 * seam->max_edge[i];
    if (!(gap <= bound + 1e-12 * (1 + bound))) {
      aligned = 0;
      continue;
    }
    if (gap > rep->seam_max_gap)
      rep->seam_max_gap = gap;
    rep->seam_segments_copied++;
    for (long k = k0; k <= k1; k++)
      gf_uf_union_low(parent, (uint32_t)(((k % P) + P) % P), (uint32_t)gf_param_mirror_pixel(C, k, P));
  }
  for (long k = 0; k < P; k++) {
    long r = gf_uf_find(parent, (uint32_t)k);
    if (r == k)
      continue;
    size_t dst = perimeter_pixel(k, n), src = perimeter_pixel(r, n);
    rep->seam_pixels++;
    memcpy(img->positions + 3 * dst, img->positions + 3 * src, 3 * sizeof(float));
    if (img->normals)
      memcpy(img->normals + 3 * dst, img->normals + 3 * src, 3 * sizeof(float));
    if (img->colors)
      memcpy(img->colors + 3 * dst, img->colors + 3 * src, 3 * sizeof(float));
  }
  free(parent);
  rep->seam_aligned = aligned;
  return GF_OK;
}

gf_status gf_gimage_seam_step(const gf_mesh *mesh, uint32_t *step, gf_error *err) {
  *step = 0;
  if (!mesh || !mesh->uv)
    return gf_error_set(err, GF_ERR_INVALID, "the mesh has no uv");
  for (size_t i = 0; i < 3 * mesh->face_count; i++)
    if (mesh->faces[i] >= mesh->vertex_count)
      return gf_error_set(err, GF_ERR_INVALID, "face %zu names a vertex out of range", i / 3);
  gimage_seam seam;
  gf_status s = gimage_seam_analyze(mesh, &seam, err);
  if (!s)
    *step = seam.seam_step;
  gimage_seam_free(&seam);
  return s;
}
