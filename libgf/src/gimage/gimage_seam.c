/* The cut's two sides on the border of a geometry image (Gu, Gortler and
 * Hoppe 2002, section 5.1: "the two sides of a cut-path ... must be sampled
 * identically"), under the seam contract of formats/mesh-uv.md.
 *
 * The uv mesh's boundary is one loop along the square's border, walked by
 * the perimeter coordinate sigma. Two boundary edges are mates when their
 * end positions are bitwise equal crosswise (a->b against b->a): the two
 * copies of one cut edge. Runs of consecutive edges whose mates are also
 * consecutive (mirrored) form the maximal cut segments; a run ends where the
 * cut branches, turns back at a leaf, or meets the input's own boundary.
 * gf-param lays the two copies of a segment out with equal sigma length,
 * mirrored, end points on multiples of 1/L; so when L divides N-1 the pixel
 * at perimeter index K0 + i of one copy is the same surface point as the
 * pixel at T1 - i of the other, and copying one onto the other makes the two
 * sides bitwise identical. Several segments meet at the cut's nodes, so the
 * pixels are joined in a union-find and each class takes the values of its
 * member with the lowest perimeter index. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "gf/param.h"
#include "gimage_internal.h"

#define BORDER_TOLERANCE 1e-9
#define STEP_TOLERANCE 1e-9
#define PIXEL_TOLERANCE 1e-6
#define MAX_STEP_LOG2 16

typedef struct bedge {
  uint32_t a, b;   /* vertices, in the face's winding order */
  double s, e;     /* sigma of a and of b, e > s (unwrapped) */
  uint32_t pa, pb; /* position ids */
} bedge;

/* formats/mesh-uv.md's perimeter coordinate, read as gf-param reads it
 * (gf/param.h) but with a tolerance for uv that went through decimal text. */
static int border_sigma(double u, double v, double *sigma) {
  return gf_param_border_sigma(u, v, BORDER_TOLERANCE, sigma);
}

static uint64_t mix(uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdull;
  k ^= k >> 33;
  return k;
}

/* A set of 64-bit keys with a value each; open addressing. */
typedef struct keymap {
  uint64_t *keys; /* key + 1; 0 is empty */
  uint32_t *vals;
  size_t cap;
} keymap;

static int keymap_init(keymap *m, size_t count) {
  m->cap = 16;
  while (m->cap < 2 * count)
    m->cap <<= 1;
  m->keys = calloc(m->cap, sizeof *m->keys);
  m->vals = malloc(m->cap * sizeof *m->vals);
  return m->keys && m->vals ? 0 : -1;
}

static void keymap_free(keymap *m) {
  free(m->keys);
  free(m->vals);
}

/* Inserts key (keeping the first value) and returns its slot's value. */
static uint32_t keymap_put(keymap *m, uint64_t key, uint32_t val) {
  size_t h = (size_t)mix(key) & (m->cap - 1);
  while (m->keys[h]) {
    if (m->keys[h] == key + 1)
      return m->vals[h];
    h = (h + 1) & (m->cap - 1);
  }
  m->keys[h] = key + 1;
  m->vals[h] = val;
  return val;
}

static int keymap_get(const keymap *m, uint64_t key, uint32_t *val) {
  size_t h = (size_t)mix(key) & (m->cap - 1);
  while (m->keys[h]) {
    if (m->keys[h] == key + 1) {
      *val = m->vals[h];
      return 1;
    }
    h = (h + 1) & (m->cap - 1);
  }
  return 0;
}

static int cmp_bedge(const void *x, const void *y) {
  const bedge *a = x, *b = y;
  if (a->s != b->s)
    return a->s < b->s ? -1 : 1;
  return (a->a > b->a) - (a->a < b->a);
}

/* The smallest power of two L with sigma a multiple of 1/L, or 0. */
static uint32_t step_of(double sigma) {
  return gf_param_seam_step_of(sigma, STEP_TOLERANCE, MAX_STEP_LOG2);
}

static double dist3(const double *p, const double *q) {
  double d = 0;
  for (int k = 0; k < 3; k++)
    d += (p[k] - q[k]) * (p[k] - q[k]);
  return sqrt(d);
}

gf_status gimage_seam_analyze(const gf_mesh *m, gimage_seam *seam, gf_error *err) {
  memset(seam, 0, sizeof *seam);
  size_t nf = m->face_count, nv = m->vertex_count;
  /* A boundary edge of a disk laid out on the square joins two vertices on
   * the border: only those edges need looking at (a few per border pixel,
   * instead of every edge of the mesh). */
  unsigned char *on = malloc(nv + 1);
  if (!on)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory finding the boundary");
  for (size_t v = 0; v < nv; v++) {
    double sg;
    on[v] = (unsigned char)border_sigma(m->uv[2 * v], m->uv[2 * v + 1], &sg);
  }
  size_t candidates = 0;
  for (size_t f = 0; f < nf; f++)
    for (int k = 0; k < 3; k++)
      candidates += on[m->faces[3 * f + k]] && on[m->faces[3 * f + (k + 1) % 3]];
  keymap directed = {0};
  if (keymap_init(&directed, candidates)) {
    free(on);
    keymap_free(&directed);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory finding the boundary");
  }
  for (size_t f = 0; f < nf; f++)
    for (int k = 0; k < 3; k++) {
      uint64_t a = m->faces[3 * f + k], b = m->faces[3 * f + (k + 1) % 3];
      if (on[a] && on[b])
        keymap_put(&directed, a << 32 | b, 0);
    }
  size_t count = 0, cap = 64;
  bedge *e = malloc(cap * sizeof *e);
  if (!e) {
    free(on);
    keymap_free(&directed);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory finding the boundary");
  }
  int on_border = 1;
  for (size_t f = 0; f < nf; f++)
    for (int k = 0; k < 3; k++) {
      uint32_t a = m->faces[3 * f + k], b = m->faces[3 * f + (k + 1) % 3], dummy;
      if (!on[a] || !on[b] || a == b || keymap_get(&directed, (uint64_t)b << 32 | a, &dummy))
        continue;
      if (count == cap) {
        bedge *ne = realloc(e, 2 * cap * sizeof *e);
        if (!ne) {
          free(e), free(on);
          keymap_free(&directed);
          return gf_error_set(err, GF_ERR_NOMEM, "out of memory finding the boundary");
        }
        e = ne;
        cap *= 2;
      }
      bedge *be = &e[count++];
      be->a = a, be->b = b;
      border_sigma(m->uv[2 * (size_t)a], m->uv[2 * (size_t)a + 1], &be->s);
      border_sigma(m->uv[2 * (size_t)b], m->uv[2 * (size_t)b + 1], &be->e);
      if (be->e <= be->s)
        be->e += 4;
    }
  keymap_free(&directed);
  free(on);
  /* Position ids of the boundary's vertices: weld their positions. */
  double *bp = calloc((2 * count + 1) * 3, sizeof *bp);
  uint32_t *ids = malloc((2 * count + 1) * sizeof *ids);
  if (!bp || !ids) {
    free(bp), free(ids), free(e);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory finding the boundary");
  }
  for (size_t i = 0; i < count; i++) {
    memcpy(bp + 6 * i, m->positions + 3 * (size_t)e[i].a, 3 * sizeof(double));
    memcpy(bp + 6 * i + 3, m->positions + 3 * (size_t)e[i].b, 3 * sizeof(double));
  }
  if (gimage_weld(bp, 2 * count, 3 * sizeof(double), 3 * sizeof(double), ids)) {
    free(bp), free(ids), free(e);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory finding the boundary");
  }
  for (size_t i = 0; i < count; i++)
    e[i].pa = ids[2 * i], e[i].pb = ids[2 * i + 1];
  free(bp);
  free(ids);
  seam->boundary_edges = count;
  seam->open_edges = count;
  if (!count || !on_border) {
    seam->on_border = count ? 0 : 1;
    free(e);
    return GF_OK;
  }
  qsort(e, count, sizeof *e, cmp_bedge);
  /* One loop, once around: each edge ends where the next begins. */
  double total = 0;
  for (size_t i = 0; i < count; i++) {
    total += e[i].e - e[i].s;
    if (e[i].b != e[(i + 1) % count].a)
      on_border = 0;
  }
  if (fabs(total - 4) > 1e-6)
    on_border = 0;
  seam->on_border = on_border;
  if (!on_border) {
    free(e);
    return GF_OK;
  }
  /* Mates: the edge from pb to pa. */
  keymap byends = {0};
  int32_t *mate = malloc(count * sizeof *mate);
  if (!mate || keymap_init(&byends, count)) {
    free(mate), free(e);
    keymap_free(&byends);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory matching the seam");
  }
  for (size_t i = 0; i < count; i++)
    keymap_put(&byends, (uint64_t)e[i].pa << 32 | e[i].pb, (uint32_t)i);
  size_t open = 0;
  for (size_t i = 0; i < count; i++) {
    uint32_t j;
    mate[i] = -1;
    if (e[i].pa != e[i].pb && keymap_get(&byends, (uint64_t)e[i].pb << 32 | e[i].pa, &j) && j != i)
      mate[i] = (int32_t)j;
    else
      open++;
  }
  keymap_free(&byends);
  /* Mating must be symmetric; drop what is not. */
  for (size_t i = 0; i < count; i++)
    if (mate[i] >= 0 && mate[mate[i]] != (int32_t)i)
      mate[i] = -1, open++;
  seam->open_edges = open;
  /* continues[i]: edge i+1 extends the run of edge i. */
  unsigned char *cont = calloc(count, 1);
  if (!cont) {
    free(mate), free(e);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  }
  size_t breaks = 0, first_break = 0;
  for (size_t i = 0; i < count; i++) {
    size_t j = (i + 1) % count;
    cont[i] = mate[i] >= 0 && mate[j] >= 0 && (size_t)mate[i] == ((size_t)mate[j] + 1) % count &&
              (size_t)mate[i] != j;
    if (!cont[i] && !breaks++)
      first_break = i;
  }
  if (!breaks || count == open) {
    free(cont), free(mate), free(e);
    return GF_OK;
  }
  seam->segments = malloc(count * sizeof *seam->segments);
  if (!seam->segments) {
    free(cont), free(mate), free(e);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  }
  uint32_t step = 1;
  int step_known = 1;
  /* Walk the runs starting after a break, so none wraps unseen. */
  size_t start = (first_break + 1) % count;
  for (size_t done = 0; done < count;) {
    size_t i0 = start, len = 1;
    while (cont[(i0 + len - 1) % count] && len < count)
      len++;
    size_t i1 = (i0 + len - 1) % count;
    done += len;
    start = (i1 + 1) % count;
    if (mate[i0] < 0)
      continue;
    size_t m0 = (size_t)mate[i1], m1 = (size_t)mate[i0]; /* the mate run, m0 .. m1 */
    double s0 = e[i0].s, t0 = e[m0].s;
    if (s0 > t0)
      continue; /* the mate run, earlier in sigma, records the pair */
    gimage_seam_segment *sg = &seam->segments[seam->segment_count++];
    double ls = 0, lt = 0, me = 0;
    for (size_t k = 0; k < len; k++) {
      const bedge *x = &e[(i0 + k) % count], *y = &e[(m0 + k) % count];
      ls += x->e - x->s;
      lt += y->e - y->s;
      double dx = dist3(m->positions + 3 * (size_t)x->a, m->positions + 3 * (size_t)x->b);
      double dy = dist3(m->positions + 3 * (size_t)y->a, m->positions + 3 * (size_t)y->b);
      if (dx > me)
        me = dx;
      if (dy > me)
        me = dy;
    }
    (void)m1;
    sg->s0 = s0, sg->s1 = s0 + ls, sg->t0 = t0, sg->t1 = t0 + lt, sg->max_edge = me;
    double ends[4] = {sg->s0, sg->s1, sg->t0, sg->t1};
    for (int k = 0; k < 4; k++) {
      uint32_t L = step_of(ends[k]);
      if (!L)
        step_known = 0;
      else if (L > step)
        step = L;
    }
  }
  seam->step = seam->segment_count && step_known ? step : 0;
  free(cont), free(mate), free(e);
  return GF_OK;
}

void gimage_seam_free(gimage_seam *seam) {
  if (!seam)
    return;
  free(seam->segments);
  memset(seam, 0, sizeof *seam);
}

/* Offset in the image of border pixel k (the cycle of gimage_border_pixel). */
static size_t perimeter_pixel(long k, long n) {
  uint32_t x, y;
  gimage_border_pixel((uint32_t)n, (uint32_t)k, &x, &y);
  return (size_t)y * (size_t)n + (size_t)x;
}

static int near_integer(double x, long *out) {
  double r = floor(x + 0.5);
  *out = (long)r;
  return fabs(x - r) <= PIXEL_TOLERANCE;
}

gf_status gimage_seam_apply(const gimage_seam *seam, gf_gimage *img, gf_gimage_report *rep,
                            gf_error *err) {
  rep->seam_step = seam->step;
  rep->seam_segments = seam->segment_count;
  rep->boundary_edges = seam->boundary_edges;
  rep->open_boundary_edges = seam->open_edges;
  rep->seam_aligned = seam->on_border || seam->open_edges == seam->boundary_edges;
  if (!seam->segment_count)
    return GF_OK;
  long n = img->size, M = n - 1, P = 4 * M;
  uint32_t *parent = malloc((size_t)P * sizeof *parent);
  if (!parent)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  for (long k = 0; k < P; k++)
    parent[k] = (uint32_t)k;
  int aligned = 1;
  for (size_t i = 0; i < seam->segment_count; i++) {
    const gimage_seam_segment *sg = &seam->segments[i];
    /* Pixel k of one copy mirrors to C - k on the other, C = K0 + T1: both
     * are pixels whenever C is whole, even where the segment's ends are not
     * (N-1 no multiple of L). An end off the grid is harmless at a leaf,
     * where the copies fold onto each other, but at a node of the cut the
     * segments that meet there leave a hole around it. */
    double K0 = sg->s0 * M, K1 = sg->s1 * M, T0 = sg->t0 * M, T1 = sg->t1 * M;
    long C, e0, e1;
    if (fabs((K1 - K0) - (T1 - T0)) > PIXEL_TOLERANCE || !near_integer(K0 + T1, &C)) {
      aligned = 0;
      continue;
    }
    int leaf0 = fabs(remainder(sg->s0 - sg->t1, 4.0)) <= 1e-9;
    int leaf1 = fabs(remainder(sg->s1 - sg->t0, 4.0)) <= 1e-9;
    if ((!leaf0 && !near_integer(K0, &e0)) || (!leaf1 && !near_integer(K1, &e1)))
      aligned = 0;
    long k0 = (long)ceil(K0 - PIXEL_TOLERANCE), k1 = (long)floor(K1 + PIXEL_TOLERANCE);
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
    double bound = 2 * sg->max_edge;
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
  rep->seam_aligned = aligned && seam->on_border;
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
    *step = seam.step;
  gimage_seam_free(&seam);
  return s;
}
