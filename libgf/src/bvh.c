/* Bounding volume hierarchy over triangles: binned SAH build (Wald, "On fast
 * Construction of SAH-based Bounding Volume Hierarchies", IEEE RT 2007) and
 * first-hit queries, single rays and fans (packets of rays from one origin,
 * Wald, Slusallek, Benthin and Wagner, "Interactive Rendering with Coherent
 * Ray Tracing", EG 2001), all over the watertight test of ray_triangle.h.
 *
 * Exactness does not depend on the tree: node boxes are padded beyond the
 * rounding of both the slab test and the triangle test (gf/bvh.h), so a query
 * sees every triangle the test would hit, and the winner is chosen by the
 * total order (t, triangle index). Hence the brute-force reference, the
 * single-ray query and the fan query agree bit for bit. */
#include <float.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

#include "bvh_internal.h"
#include "gf/bvh.h"
#include "ray_triangle.h"

#define BINS 16
#define MAX_DEPTH 48    /* beyond this, ranges are halved without SAH */
#define STACK_SIZE 128  /* > MAX_DEPTH + log2(GF_BVH_MAX_TRIANGLES) + 1 */
#define COST_NODE 1.0f  /* SAH: cost of one box test ... */
#define COST_TRI 1.5f   /* ... and of one triangle test */
#define PARALLEL_MIN 65536 /* below this, the build stays on one thread */

typedef struct build_ref {
  float lo[3], hi[3], c[3];
  uint32_t tri;
} build_ref;

typedef struct builder {
  build_ref *refs;
  bvh_node *nodes;
  size_t node_count, node_cap;
  unsigned max_leaf;
  int depth;
} builder;

static float box_area(const float lo[3], const float hi[3]) {
  float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
  return 2.0f * (dx * dy + dy * dz + dz * dx);
}

static void box_empty(float lo[3], float hi[3]) {
  for (int k = 0; k < 3; k++) {
    lo[k] = FLT_MAX;
    hi[k] = -FLT_MAX;
  }
}

static void box_grow(float lo[3], float hi[3], const float blo[3], const float bhi[3]) {
  for (int k = 0; k < 3; k++) {
    if (blo[k] < lo[k]) lo[k] = blo[k];
    if (bhi[k] > hi[k]) hi[k] = bhi[k];
  }
}

typedef struct split {
  int axis; /* -1: none found */
  int bin;  /* refs with bin < this go left */
  float cost;
  float clo, scale;
} split;

/* Evaluates BINS-1 planes per axis over the centroid bounds. */
static split find_split(const build_ref *refs, size_t n, const float clo[3],
                        const float chi[3]) {
  split best = {-1, 0, FLT_MAX, 0, 0};
  struct {
    float lo[3], hi[3];
    size_t count;
  } bins[3][BINS];
  float scale[3];
  for (int k = 0; k < 3; k++) {
    float ext = chi[k] - clo[k];
    scale[k] = ext > 0 ? (float)BINS * (1.0f - 1e-6f) / ext : 0.0f;
    for (int b = 0; b < BINS; b++) {
      box_empty(bins[k][b].lo, bins[k][b].hi);
      bins[k][b].count = 0;
    }
  }
  for (size_t i = 0; i < n; i++) {
    const build_ref *r = &refs[i];
    for (int k = 0; k < 3; k++) {
      if (scale[k] == 0) continue;
      int b = (int)((r->c[k] - clo[k]) * scale[k]);
      if (b < 0) b = 0;
      if (b >= BINS) b = BINS - 1;
      box_grow(bins[k][b].lo, bins[k][b].hi, r->lo, r->hi);
      bins[k][b].count++;
    }
  }
  for (int k = 0; k < 3; k++) {
    if (scale[k] == 0) continue;
    float right_area[BINS];
    size_t right_count[BINS];
    float lo[3], hi[3];
    box_empty(lo, hi);
    size_t cnt = 0;
    for (int b = BINS - 1; b > 0; b--) {
      box_grow(lo, hi, bins[k][b].lo, bins[k][b].hi);
      cnt += bins[k][b].count;
      right_area[b] = cnt ? box_area(lo, hi) : 0;
      right_count[b] = cnt;
    }
    box_empty(lo, hi);
    cnt = 0;
    for (int b = 1; b < BINS; b++) {
      box_grow(lo, hi, bins[k][b - 1].lo, bins[k][b - 1].hi);
      cnt += bins[k][b - 1].count;
      if (cnt == 0 || right_count[b] == 0) continue;
      float cost = (float)cnt * box_area(lo, hi) + (float)right_count[b] * right_area[b];
      if (cost < best.cost) {
        best.cost = cost;
        best.axis = k;
        best.bin = b;
        best.clo = clo[k];
        best.scale = scale[k];
      }
    }
  }
  return best;
}

static int ref_bin(const build_ref *r, const split *s) {
  int b = (int)((r->c[s->axis] - s->clo) * s->scale);
  if (b < 0) b = 0;
  if (b >= BINS) b = BINS - 1;
  return b;
}

/* Partitions refs[begin, end) and returns the first index of the right side;
 * returns begin when the node should be a leaf. */
static size_t choose_partition(builder *bd, size_t begin, size_t end, int depth, float lo[3],
                               float hi[3], int *axis) {
  build_ref *refs = bd->refs;
  size_t n = end - begin;
  float clo[3], chi[3];
  box_empty(lo, hi);
  box_empty(clo, chi);
  for (size_t i = begin; i < end; i++) {
    box_grow(lo, hi, refs[i].lo, refs[i].hi);
    box_grow(clo, chi, refs[i].c, refs[i].c);
  }
  *axis = 0;
  if (n <= 1) return begin;
  if (depth < MAX_DEPTH) {
    split s = find_split(refs + begin, n, clo, chi);
    float area = box_area(lo, hi);
    if (s.axis >= 0) {
      float split_cost = COST_NODE + COST_TRI * (area > 0 ? s.cost / area : (float)n);
      float leaf_cost = COST_TRI * (float)n;
      if (n <= bd->max_leaf && leaf_cost <= split_cost) return begin;
      size_t i = begin, j = end;
      while (i < j) {
        if (ref_bin(&refs[i], &s) < s.bin) {
          i++;
        } else {
          build_ref t = refs[i];
          refs[i] = refs[--j];
          refs[j] = t;
        }
      }
      *axis = s.axis;
      if (i > begin && i < end) return i;
    }
  }
  /* All centroids coincide (or the tree got too deep): a leaf if small
   * enough, else halves in the current order, which is as exact as any. */
  if (n <= bd->max_leaf) return begin;
  return begin + n / 2;
}

static size_t build_node(builder *bd, size_t begin, size_t end, int depth);

static void make_node(builder *bd, size_t idx, size_t begin, size_t end, int depth,
                      size_t mid, const float lo[3], const float hi[3], int axis) {
  bvh_node *nd = &bd->nodes[idx];
  memcpy(nd->lo, lo, sizeof nd->lo);
  memcpy(nd->hi, hi, sizeof nd->hi);
  if (mid == begin) {
    nd->index = (uint32_t)begin;
    nd->count = (uint16_t)(end - begin);
    nd->axis = 0;
    if (depth > bd->depth) bd->depth = depth;
    return;
  }
  nd->count = 0;
  nd->axis = (uint16_t)axis;
  build_node(bd, begin, mid, depth + 1);
  size_t right = build_node(bd, mid, end, depth + 1);
  bd->nodes[idx].index = (uint32_t)right;
}

static size_t build_node(builder *bd, size_t begin, size_t end, int depth) {
  size_t idx = bd->node_count++;
  float lo[3], hi[3];
  int axis;
  size_t mid = choose_partition(bd, begin, end, depth, lo, hi, &axis);
  make_node(bd, idx, begin, end, depth, mid, lo, hi, axis);
  return idx;
}

typedef struct subtree_job {
  builder bd;
  size_t begin, end;
  int depth;
} subtree_job;

static void *subtree_thread(void *arg) {
  subtree_job *j = arg;
  build_node(&j->bd, j->begin, j->end, j->depth);
  return NULL;
}

/* Builds the root's right subtree on a second thread into its own node
 * array, then appends it: the same nodes in the same order as the serial
 * build. */
static int build_parallel(builder *bd, size_t n) {
  float lo[3], hi[3];
  int axis;
  size_t mid = choose_partition(bd, 0, n, 0, lo, hi, &axis);
  if (mid == 0) {
    make_node(bd, 0, 0, n, 0, mid, lo, hi, axis);
    bd->node_count = 1;
    return 1;
  }
  bd->node_count = 1;
  subtree_job job;
  job.bd = *bd;
  job.bd.node_count = 0;
  job.bd.node_cap = 2 * (n - mid);
  job.bd.nodes = malloc(job.bd.node_cap * sizeof(bvh_node));
  job.bd.depth = 0;
  job.begin = mid;
  job.end = n;
  job.depth = 1;
  pthread_t th;
  int threaded = job.bd.nodes && pthread_create(&th, NULL, subtree_thread, &job) == 0;
  if (!job.bd.nodes) return 0;
  if (!threaded) subtree_thread(&job);
  bvh_node *root = &bd->nodes[0];
  memcpy(root->lo, lo, sizeof root->lo);
  memcpy(root->hi, hi, sizeof root->hi);
  root->count = 0;
  root->axis = (uint16_t)axis;
  build_node(bd, 0, mid, 1);
  if (threaded) pthread_join(th, NULL);
  size_t off = bd->node_count;
  for (size_t i = 0; i < job.bd.node_count; i++) {
    bvh_node nd = job.bd.nodes[i];
    if (nd.count == 0) nd.index += (uint32_t)off;
    bd->nodes[off + i] = nd;
  }
  bd->nodes[0].index = (uint32_t)off;
  bd->node_count += job.bd.node_count;
  if (job.bd.depth > bd->depth) bd->depth = job.bd.depth;
  free(job.bd.nodes);
  return 1;
}

/* Rounds lo - pad down and hi + pad up to float, so the padded box really
 * is larger even where pad is below a float ulp of the coordinate. */
static float pad_down(float x, double pad) {
  double want = (double)x - pad;
  float f = (float)want;
  if ((double)f > want) f = nextafterf(f, -INFINITY);
  return f;
}

static float pad_up(float x, double pad) {
  double want = (double)x + pad;
  float f = (float)want;
  if ((double)f < want) f = nextafterf(f, INFINITY);
  return f;
}

static int same3(const float *a, const float *b) {
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

/* Builds the tree over refs[0, n) (reordered in place) and pads its boxes. */
static int build_tree(build_ref *refs, size_t n, unsigned max_leaf, int threads, double pad,
                      bvh_node **nodes, size_t *node_count, int *depth) {
  builder bd = {refs, NULL, 0, 2 * n, max_leaf, 0};
  bd.nodes = malloc(bd.node_cap * sizeof(bvh_node));
  if (!bd.nodes) return 0;
  if (threads >= 2 && n >= PARALLEL_MIN) {
    if (!build_parallel(&bd, n)) {
      free(bd.nodes);
      return 0;
    }
  } else {
    build_node(&bd, 0, n, 0);
  }
  for (size_t i = 0; i < bd.node_count; i++)
    for (int k = 0; k < 3; k++) {
      bd.nodes[i].lo[k] = pad_down(bd.nodes[i].lo[k], pad);
      bd.nodes[i].hi[k] = pad_up(bd.nodes[i].hi[k], pad);
    }
  *nodes = bd.nodes;
  *node_count = bd.node_count;
  *depth = bd.depth;
  return 1;
}

static double pad_of(const float lo[3], const float hi[3]) {
  double ext = 0;
  for (int k = 0; k < 3; k++) {
    double e = (double)hi[k] - (double)lo[k];
    if (e > ext) ext = e;
  }
  return ext * GF_BVH_PAD_FRACTION;
}

static void ref_finish(build_ref *r) {
  for (int k = 0; k < 3; k++) r->c[k] = 0.5f * r->lo[k] + 0.5f * r->hi[k];
}

gf_status gf_bvh_build(const float *positions, size_t vertex_count, const uint32_t *triangles,
                       size_t triangle_count, const gf_bvh_options *options, gf_bvh **out,
                       gf_error *err) {
  *out = NULL;
  if (triangle_count > GF_BVH_MAX_TRIANGLES)
    return gf_error_set(err, GF_ERR_LIMIT, "%zu triangles is above the BVH limit of %zu",
                        triangle_count, GF_BVH_MAX_TRIANGLES);
  if (triangle_count && (!positions || !triangles))
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_bvh_build: NULL positions or triangles");
  unsigned max_leaf = options && options->max_leaf_size ? options->max_leaf_size : 8;
  if (max_leaf > 255) max_leaf = 255;
  int threads = options && options->threads ? options->threads : 2;

  gf_bvh *b = calloc(1, sizeof *b);
  build_ref *refs = triangle_count ? malloc(triangle_count * sizeof *refs) : NULL;
  if (!b || (triangle_count && !refs)) {
    free(b);
    free(refs);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a BVH of %zu triangles",
                        triangle_count);
  }
  size_t n = 0;
  box_empty(b->lo, b->hi);
  for (size_t i = 0; i < triangle_count; i++) {
    const uint32_t *t = &triangles[3 * i];
    if (t[0] >= vertex_count || t[1] >= vertex_count || t[2] >= vertex_count) {
      free(refs);
      free(b);
      return gf_error_set(err, GF_ERR_INVALID,
                          "triangle %zu names a vertex out of range (%zu vertices)", i,
                          vertex_count);
    }
    const float *p[3] = {&positions[3 * (size_t)t[0]], &positions[3 * (size_t)t[1]],
                         &positions[3 * (size_t)t[2]]};
    for (int c = 0; c < 3; c++)
      if (!isfinite(p[c][0]) || !isfinite(p[c][1]) || !isfinite(p[c][2])) {
        free(refs);
        free(b);
        return gf_error_set(err, GF_ERR_INVALID, "vertex %u has a non-finite coordinate",
                            t[c]);
      }
    /* Two corners at one position: the edge functions cancel exactly, so
     * the watertight test can never report a hit; leave it out. */
    if (same3(p[0], p[1]) || same3(p[1], p[2]) || same3(p[2], p[0])) continue;
    build_ref *r = &refs[n++];
    for (int k = 0; k < 3; k++) {
      float a = p[0][k], bb = p[1][k], c = p[2][k];
      r->lo[k] = fminf(a, fminf(bb, c));
      r->hi[k] = fmaxf(a, fmaxf(bb, c));
    }
    ref_finish(r);
    r->tri = (uint32_t)i;
    box_grow(b->lo, b->hi, r->lo, r->hi);
  }
  b->tri_count = n;
  if (n == 0) {
    free(refs);
    *out = b;
    return GF_OK;
  }
  b->pad = pad_of(b->lo, b->hi);
  b->tris = malloc(n * 9 * sizeof(float));
  b->ids = malloc(n * sizeof(uint32_t));
  if (!b->tris || !b->ids ||
      !build_tree(refs, n, max_leaf, threads, b->pad, &b->nodes, &b->node_count, &b->depth)) {
    free(refs);
    gf_bvh_free(b);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a BVH of %zu triangles",
                        triangle_count);
  }
  for (size_t i = 0; i < n; i++) {
    const uint32_t *t = &triangles[3 * (size_t)refs[i].tri];
    for (int c = 0; c < 3; c++)
      memcpy(&b->tris[9 * i + 3 * c], &positions[3 * (size_t)t[c]], 3 * sizeof(float));
    b->ids[i] = refs[i].tri;
  }
  free(refs);
  *out = b;
  return GF_OK;
}

gf_status gf_bvh_build_mesh(const gf_mesh *mesh, const gf_bvh_options *options, gf_bvh **out,
                            gf_error *err) {
  *out = NULL;
  if (mesh->vertex_count > GF_MESH_MAX_ELEMENTS || mesh->face_count > GF_BVH_MAX_TRIANGLES)
    return gf_error_set(err, GF_ERR_LIMIT, "mesh too large for a BVH");
  float *p = malloc((mesh->vertex_count ? mesh->vertex_count : 1) * 3 * sizeof(float));
  if (!p) return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  for (size_t i = 0; i < 3 * mesh->vertex_count; i++) p[i] = (float)mesh->positions[i];
  gf_status s = gf_bvh_build(p, mesh->vertex_count, mesh->faces, mesh->face_count, options, out,
                             err);
  free(p);
  return s;
}

void gf_bvh_free(gf_bvh *b) {
  if (!b) return;
  free(b->nodes);
  free(b->tris);
  free(b->ids);
  free(b);
}

size_t gf_bvh_memory(const gf_bvh *b) {
  return sizeof *b + b->node_count * sizeof(bvh_node) + b->tri_count * (9 * sizeof(float) + 4);
}

size_t gf_bvh_triangle_count(const gf_bvh *b) { return b->tri_count; }
size_t gf_bvh_node_count(const gf_bvh *b) { return b->node_count; }

int gf_bvh_bounds(const gf_bvh *b, float lo[3], float hi[3]) {
  if (!b->tri_count) return 0;
  memcpy(lo, b->lo, sizeof b->lo);
  memcpy(hi, b->hi, sizeof b->hi);
  return 1;
}

float bvh_box_inverse(float d) {
  const float tiny = 1e-30f;
  return 1.0f / (fabsf(d) > tiny ? d : copysignf(tiny, d));
}

/* Slab test of one ray: the box's parameter interval [*tn, *tf]. */
static inline void slab(const bvh_node *nd, const float org[3], const float inv[3], float *tn,
                        float *tf) {
  float n = -FLT_MAX, f = FLT_MAX;
  for (int k = 0; k < 3; k++) {
    float t0 = (nd->lo[k] - org[k]) * inv[k];
    float t1 = (nd->hi[k] - org[k]) * inv[k];
    float a = t0 < t1 ? t0 : t1, b = t0 < t1 ? t1 : t0;
    if (a > n) n = a;
    if (b < f) f = b;
  }
  *tn = n;
  *tf = f;
}

int bvh_ray_reaches(const gf_bvh *b, const float org[3], const float inv[3], float tmax) {
  if (!b->node_count) return 0;
  float tn, tf;
  slab(&b->nodes[0], org, inv, &tn, &tf);
  if (tn < 0) tn = 0;
  if (tf > tmax) tf = tmax;
  return tn <= tf;
}

enum { QUERY_FIRST, QUERY_LAST, QUERY_ANY };

static int query(const gf_bvh *b, const gf_ray *ray, int mode, gf_hit *hit) {
  if (hit) {
    hit->triangle = GF_BVH_MISS;
    hit->t = hit->u = hit->v = 0;
  }
  if (!b->node_count) return 0;
  if (!isfinite(ray->org[0]) || !isfinite(ray->org[1]) || !isfinite(ray->org[2])) return 0;
  rt_ray r;
  if (!rt_ray_setup(&r, ray->org, ray->dir)) return 0;
  const float tmin = ray->tmin, tmax = ray->tmax;
  if (!(tmin <= tmax)) return 0;
  float inv[3];
  int neg[3];
  for (int k = 0; k < 3; k++) {
    inv[k] = bvh_box_inverse(ray->dir[k]);
    neg[k] = inv[k] < 0;
  }
  float best_t = mode == QUERY_LAST ? tmin : tmax, best_u = 0, best_v = 0;
  uint32_t best_id = GF_BVH_MISS;
  uint32_t stack[STACK_SIZE];
  int sp = 0;
  uint32_t node = 0;
  for (;;) {
    const bvh_node *nd = &b->nodes[node];
    float tn, tf;
    slab(nd, ray->org, inv, &tn, &tf);
    float lo = mode == QUERY_LAST ? best_t : tmin;
    float hi = mode == QUERY_FIRST ? best_t : tmax;
    if (tn < lo) tn = lo;
    if (tf > hi) tf = hi;
    if (tn <= tf) {
      if (nd->count) {
        for (uint32_t i = nd->index, e = nd->index + nd->count; i < e; i++) {
          const float *p = &b->tris[9 * (size_t)i];
          float t, u, v;
          if (!rt_intersect(&r, p, p + 3, p + 6, tmin, tmax, &t, &u, &v)) continue;
          uint32_t id = b->ids[i];
          int better;
          if (mode == QUERY_ANY) {
            better = 1;
          } else if (mode == QUERY_FIRST) {
            better = t < best_t || (t == best_t && id < best_id);
          } else {
            better = t > best_t || (t == best_t && id < best_id);
          }
          if (better) {
            best_t = t;
            best_u = u;
            best_v = v;
            best_id = id;
            if (mode == QUERY_ANY) goto done;
          }
        }
      } else {
        uint32_t first = node + 1, second = nd->index;
        /* Nearest child first for first hits, farthest first for last hits. */
        if (neg[nd->axis] != (mode == QUERY_LAST)) {
          uint32_t t = first;
          first = second;
          second = t;
        }
        stack[sp++] = second;
        node = first;
        continue;
      }
    }
    if (sp == 0) break;
    node = stack[--sp];
  }
done:
  if (best_id == GF_BVH_MISS) return 0;
  if (hit) {
    hit->triangle = best_id;
    hit->t = best_t;
    hit->u = best_u;
    hit->v = best_v;
  }
  return 1;
}

int gf_bvh_intersect(const gf_bvh *b, const gf_ray *ray, gf_hit *hit) {
  gf_hit h;
  return query(b, ray, QUERY_FIRST, hit ? hit : &h);
}

int gf_bvh_intersect_last(const gf_bvh *b, const gf_ray *ray, gf_hit *hit) {
  gf_hit h;
  return query(b, ray, QUERY_LAST, hit ? hit : &h);
}

int gf_bvh_occluded(const gf_bvh *b, const gf_ray *ray) { return query(b, ray, QUERY_ANY, NULL); }

/* ---- Fans: packets of rays from one origin -------------------------------- */

static inline bvh_v4f vmin(bvh_v4f a, bvh_v4f b) {
#if defined(__SSE__)
  return (bvh_v4f)_mm_min_ps((__m128)a, (__m128)b);
#else
  bvh_v4i m = a < b;
  return (bvh_v4f)(((bvh_v4i)a & m) | ((bvh_v4i)b & ~m));
#endif
}

static inline bvh_v4f vmax(bvh_v4f a, bvh_v4f b) {
#if defined(__SSE__)
  return (bvh_v4f)_mm_max_ps((__m128)a, (__m128)b);
#else
  bvh_v4i m = a > b;
  return (bvh_v4f)(((bvh_v4i)a & m) | ((bvh_v4i)b & ~m));
#endif
}

static inline bvh_v4f vsel(bvh_v4i m, bvh_v4f a, bvh_v4f b) {
  return (bvh_v4f)(((bvh_v4i)a & m) | ((bvh_v4i)b & ~m));
}

static inline bvh_v4i vseli(bvh_v4i m, bvh_v4i a, bvh_v4i b) { return (a & m) | (b & ~m); }

/* One bit per lane that is set. */
static inline unsigned vbits(bvh_v4i m) {
#if defined(__SSE__)
  return (unsigned)_mm_movemask_ps((__m128)m);
#else
  return (m[0] ? 1u : 0u) | (m[1] ? 2u : 0u) | (m[2] ? 4u : 0u) | (m[3] ? 8u : 0u);
#endif
}

/* The one lane whose edge functions came out exactly zero in float: the
 * scalar test with its double fallback, then the same update rule. */
static void fan_lane_scalar(const gf_bvh *b, bvh_fan *f, int g, int l, const float a[3],
                            const float bb[3], const float c[3], uint32_t i) {
  rt_ray r;
  r.org[0] = f->org[0];
  r.org[1] = f->org[1];
  r.org[2] = f->org[2];
  r.kx = f->kx;
  r.ky = f->ky;
  r.kz = f->kz;
  r.sx = f->sx[g][l];
  r.sy = f->sy[g][l];
  r.sz = f->sz[g][l];
  float t, u, v;
  if (!rt_intersect_rel(&r, a, bb, c, 0.0f, f->tmax[g][l], &t, &u, &v)) return;
  int32_t id = (int32_t)b->ids[i];
  if (t < f->t[g][l] || (t == f->t[g][l] && id < f->prim[g][l])) {
    f->t[g][l] = t;
    f->b1[g][l] = u;
    f->b2[g][l] = v;
    f->prim[g][l] = id;
  }
}

static void fan_leaf(const gf_bvh *b, bvh_fan *f, const bvh_node *nd, const bvh_v4i *live) {
  const int kx = f->kx, ky = f->ky, kz = f->kz;
  for (uint32_t i = nd->index, e = nd->index + nd->count; i < e; i++) {
    const float *p = &b->tris[9 * (size_t)i];
    const float a[3] = {p[0] - f->org[0], p[1] - f->org[1], p[2] - f->org[2]};
    const float bb[3] = {p[3] - f->org[0], p[4] - f->org[1], p[5] - f->org[2]};
    const float c[3] = {p[6] - f->org[0], p[7] - f->org[1], p[8] - f->org[2]};
    const float akx = a[kx], aky = a[ky], akz = a[kz];
    const float bkx = bb[kx], bky = bb[ky], bkz = bb[kz];
    const float ckx = c[kx], cky = c[ky], ckz = c[kz];
    const int32_t id = (int32_t)b->ids[i];
    for (int g = 0; g < BVH_FAN_GROUPS; g++) {
      const bvh_v4f sx = f->sx[g], sy = f->sy[g];
      /* The operations of rt_intersect_rel, in its order. */
      const bvh_v4f Ax = akx - sx * akz;
      const bvh_v4f Ay = aky - sy * akz;
      const bvh_v4f Bx = bkx - sx * bkz;
      const bvh_v4f By = bky - sy * bkz;
      const bvh_v4f Cx = ckx - sx * ckz;
      const bvh_v4f Cy = cky - sy * ckz;
      const bvh_v4f U = Cx * By - Cy * Bx;
      const bvh_v4f V = Ax * Cy - Ay * Cx;
      const bvh_v4f W = Bx * Ay - By * Ax;
      const bvh_v4f zero = {0, 0, 0, 0};
      const bvh_v4i z = ((U == zero) | (V == zero) | (W == zero)) & live[g];
      const bvh_v4i neg = (U < zero) | (V < zero) | (W < zero);
      const bvh_v4i pos = (U > zero) | (V > zero) | (W > zero);
      const bvh_v4i inside = ~(neg & pos) & ~z & live[g];
      unsigned zb = vbits(z);
      if (zb) {
        for (int l = 0; l < 4; l++)
          if (zb & (1u << l)) fan_lane_scalar(b, f, g, l, a, bb, c, i);
      }
      if (!vbits(inside)) continue;
      const bvh_v4f det = U + V + W;
      const bvh_v4f sz = f->sz[g];
      const bvh_v4f Az = sz * akz;
      const bvh_v4f Bz = sz * bkz;
      const bvh_v4f Cz = sz * ckz;
      const bvh_v4f T = U * Az + V * Bz + W * Cz;
      const bvh_v4f t = T / det;
      const bvh_v4i idv = {id, id, id, id};
      const bvh_v4i hit = inside & (det != zero) & (t > zero) & (t <= f->tmax[g]) &
                          ((t < f->t[g]) | ((t == f->t[g]) & (idv < f->prim[g])));
      if (!vbits(hit)) continue;
      f->t[g] = vsel(hit, t, f->t[g]);
      f->b1[g] = vsel(hit, V / det, f->b1[g]);
      f->b2[g] = vsel(hit, W / det, f->b2[g]);
      f->prim[g] = vseli(hit, idv, f->prim[g]);
    }
  }
}

static void fan_init_live(const bvh_fan *f, bvh_v4i *live) {
  for (int g = 0; g < BVH_FAN_GROUPS; g++)
    for (int l = 0; l < 4; l++) live[g][l] = 4 * g + l < f->count ? -1 : 0;
}

static void fan_init(bvh_fan *f, bvh_v4i *live) {
  for (int g = 0; g < BVH_FAN_GROUPS; g++) {
    f->t[g] = f->tmax[g];
    for (int l = 0; l < 4; l++) {
      live[g][l] = 4 * g + l < f->count ? -1 : 0;
      f->prim[g][l] = INT32_MAX;
      f->b1[g][l] = f->b2[g][l] = 0;
    }
  }
}

/* Whether any lane of the fan can hit a triangle in the node's box before its
 * current best; l and h are the box's corners relative to the fan's origin. */
static inline unsigned fan_box_rel(const bvh_fan *f, const bvh_v4f l[3], const bvh_v4f h[3]) {
  const bvh_v4f zero = {0, 0, 0, 0};
  unsigned any = 0;
  for (int g = 0; g < BVH_FAN_GROUPS; g++) {
    const bvh_v4f x0 = l[0] * f->inv[0][g], x1 = h[0] * f->inv[0][g];
    const bvh_v4f y0 = l[1] * f->inv[1][g], y1 = h[1] * f->inv[1][g];
    const bvh_v4f z0 = l[2] * f->inv[2][g], z1 = h[2] * f->inv[2][g];
    const bvh_v4f tn = vmax(vmax(vmin(x0, x1), vmin(y0, y1)), vmax(vmin(z0, z1), zero));
    const bvh_v4f tf = vmin(vmin(vmax(x0, x1), vmax(y0, y1)), vmin(vmax(z0, z1), f->t[g]));
    any |= vbits(tn <= tf) << (4 * g);
  }
  return any;
}

/* Lane masks from the bits fan_box_rel returns. */
static inline void live_from_bits(unsigned bits, bvh_v4i *live) {
  for (int g = 0; g < BVH_FAN_GROUPS; g++)
    for (int l = 0; l < 4; l++) live[g][l] = (bits >> (4 * g + l)) & 1 ? -1 : 0;
}

static inline void node_rel(const bvh_node *nd, const float org[3], bvh_v4f l[3], bvh_v4f h[3]) {
  for (int k = 0; k < 3; k++) {
    const float a = nd->lo[k] - org[k], b = nd->hi[k] - org[k];
    const bvh_v4f va = {a, a, a, a}, vb = {b, b, b, b};
    l[k] = va;
    h[k] = vb;
  }
}

void bvh_fan_first_hit(const gf_bvh *b, bvh_fan *f) {
  bvh_v4i live[BVH_FAN_GROUPS];
  fan_init(f, live);
  if (!b->node_count) return;
  int neg[3];
  for (int k = 0; k < 3; k++) neg[k] = f->inv[k][0][0] < 0;
  uint32_t stack[STACK_SIZE];
  int sp = 0;
  uint32_t node = 0;
  for (;;) {
    const bvh_node *nd = &b->nodes[node];
    bvh_v4f l[3], h[3];
    node_rel(nd, f->org, l, h);
    if (fan_box_rel(f, l, h)) {
      if (nd->count) {
        fan_leaf(b, f, nd, live);
      } else {
        uint32_t first = node + 1, second = nd->index;
        if (neg[nd->axis]) {
          uint32_t t = first;
          first = second;
          second = t;
        }
        stack[sp++] = second;
        node = first;
        continue;
      }
    }
    if (sp == 0) break;
    node = stack[--sp];
  }
}

static void grid_leaf(const bvh_grid *G, bvh_fan *f, uint32_t block, const bvh_v4i *live);

/* Each stack entry names a node and the list of fans that reached its
 * parent; the lists live on a scratch stack whose top is reset to the end of
 * the parent's list when an entry is popped (its earlier siblings' lists are
 * dead by then). Exactly one of soup and grid is non-NULL; inlined into one
 * copy for each. */
static inline __attribute__((always_inline)) void
stream_run(const gf_bvh *soup, const bvh_grid *grid, bvh_fan *fans, int count,
           uint16_t *scratch) {
  const bvh_node *nodes = soup ? soup->nodes : grid->nodes;
  size_t node_count = soup ? soup->node_count : grid->node_count;
  bvh_v4i live[BVH_FAN_GROUPS];
  for (int p = 0; p < count; p++) fan_init(&fans[p], live);
  if (!node_count || count <= 0) return;
  int neg[3];
  for (int k = 0; k < 3; k++) neg[k] = fans[0].inv[k][0][0] < 0;
  const float *org = fans[0].org;
  struct {
    uint32_t node;
    uint32_t list, len; /* the parent's list in scratch */
  } stack[STACK_SIZE];
  for (int p = 0; p < count; p++) scratch[p] = (uint16_t)p;
  int sp = 0;
  stack[sp].node = 0;
  stack[sp].list = 0;
  stack[sp].len = (uint32_t)count;
  sp++;
  while (sp > 0) {
    sp--;
    const uint32_t node = stack[sp].node;
    const uint16_t *in = scratch + stack[sp].list;
    const uint32_t in_len = stack[sp].len;
    uint16_t *out = scratch + stack[sp].list + in_len;
    const bvh_node *nd = &nodes[node];
    bvh_v4f l[3], h[3];
    node_rel(nd, org, l, h);
    uint32_t out_len = 0;
    if (nd->count) {
      /* Only the lanes that reach the leaf's box are tested against it. */
      for (uint32_t q = 0; q < in_len; q++) {
        bvh_fan *f = &fans[in[q]];
        unsigned bits = fan_box_rel(f, l, h);
        if (!bits) continue;
        live_from_bits(bits, live);
        if (soup)
          fan_leaf(soup, f, nd, live);
        else
          grid_leaf(grid, f, grid->blocks[nd->index], live);
      }
      continue;
    }
    for (uint32_t q = 0; q < in_len; q++) {
      out[out_len] = in[q];
      out_len += fan_box_rel(&fans[in[q]], l, h) != 0;
    }
    if (!out_len) continue;
    uint32_t first = node + 1, second = nd->index;
    if (neg[nd->axis]) {
      uint32_t t = first;
      first = second;
      second = t;
    }
    const uint32_t list = (uint32_t)(out - scratch);
    stack[sp].node = second;
    stack[sp].list = list;
    stack[sp].len = out_len;
    sp++;
    stack[sp].node = first;
    stack[sp].list = list;
    stack[sp].len = out_len;
    sp++;
  }
}

size_t bvh_stream_scratch_size(const gf_bvh *b, int count) {
  return (size_t)(b->depth + 2) * (size_t)(count > 0 ? count : 1);
}

void bvh_stream_first_hit(const gf_bvh *b, bvh_fan *fans, int count, uint16_t *scratch) {
  stream_run(b, NULL, fans, count, scratch);
}

/* ---- The geometry-image BVH ---------------------------------------------- */

#define GB BVH_GRID_B
#define GV (BVH_GRID_B + 1)
/* Edge numbering within a block: horizontal H[r][c] (r <= B, c < B), vertical
 * Vv[r][c] (r < B, c <= B), diagonal D[r][c] (r, c < B), each E(P, Q) =
 * Px Qy - Py Qx from the lower-index corner to the other. */
#define EH(r, c) ((r) * GB + (c))
#define EV(r, c) (GB * GV + (r) * GV + (c))
#define ED(r, c) (2 * GB * GV + (r) * GB + (c))
#define EDGES (3 * GB * GB + 2 * GB)
#define VI(r, c) ((r) * GV + (c))

static inline const float *grid_vertex(const bvh_grid *G, uint32_t bx, uint32_t by, int r,
                                       int c) {
  uint32_t x = bx * GB + (uint32_t)c, y = by * GB + (uint32_t)r;
  /* Past the image's last pixel the block repeats it: such triangles have a
   * repeated corner and are masked out as never hit. */
  if (x >= G->size) x = G->size - 1;
  if (y >= G->size) y = G->size - 1;
  return &G->positions[3 * ((size_t)y * G->size + x)];
}

gf_status bvh_grid_build(const float *positions, uint32_t size, int threads, bvh_grid **out,
                         gf_error *err) {
  *out = NULL;
  if (size < 2) return gf_error_set(err, GF_ERR_ARGUMENT, "geometry image smaller than 2x2");
  bvh_grid *G = calloc(1, sizeof *G);
  if (!G) return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  G->positions = positions;
  G->size = size;
  G->blocks_x = G->blocks_y = (size - 1 + GB - 1) / GB;
  size_t nb = (size_t)G->blocks_x * G->blocks_y;
  build_ref *refs = malloc(nb * sizeof *refs);
  G->blocks = malloc(nb * sizeof *G->blocks);
  G->tri_valid = malloc(nb * sizeof *G->tri_valid);
  G->edge_live = malloc(nb * sizeof *G->edge_live);
  if (!refs || !G->blocks || !G->tri_valid || !G->edge_live) {
    free(refs);
    bvh_grid_free(G);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for the BVH of a %ux%u image", size,
                        size);
  }
  for (size_t i = 0; i < (size_t)size * size * 3; i++)
    if (!isfinite(positions[i])) {
      free(refs);
      bvh_grid_free(G);
      return gf_error_set(err, GF_ERR_INVALID, "pixel (%zu, %zu) has a non-finite position",
                          (i / 3) % size, (i / 3) / size);
    }
  box_empty(G->lo, G->hi);
  size_t n = 0;
  for (uint32_t by = 0; by < G->blocks_y; by++)
    for (uint32_t bx = 0; bx < G->blocks_x; bx++) {
      const float *v[GV * GV];
      for (int r = 0; r < GV; r++)
        for (int c = 0; c < GV; c++) v[VI(r, c)] = grid_vertex(G, bx, by, r, c);
      uint64_t live = 0;
      for (int r = 0; r < GV; r++)
        for (int c = 0; c < GV; c++) {
          if (c < GB && !same3(v[VI(r, c)], v[VI(r, c + 1)])) live |= 1ull << EH(r, c);
          if (r < GB && !same3(v[VI(r, c)], v[VI(r + 1, c)])) live |= 1ull << EV(r, c);
          if (r < GB && c < GB && !same3(v[VI(r, c)], v[VI(r + 1, c + 1)]))
            live |= 1ull << ED(r, c);
        }
      uint32_t valid = 0;
      build_ref *ref = &refs[n];
      box_empty(ref->lo, ref->hi);
      for (int r = 0; r < GB; r++)
        for (int c = 0; c < GB; c++) {
          /* Triangle 0: edges H(r,c), Vv(r,c+1), D(r,c); triangle 1: H(r+1,c),
           * Vv(r,c), D(r,c). A triangle is valid when its three edges are. */
          uint64_t e0 = (1ull << EH(r, c)) | (1ull << EV(r, c + 1)) | (1ull << ED(r, c));
          uint64_t e1 = (1ull << EH(r + 1, c)) | (1ull << EV(r, c)) | (1ull << ED(r, c));
          int q = 2 * (r * GB + c);
          if ((live & e0) == e0) valid |= 1u << q;
          if ((live & e1) == e1) valid |= 1u << (q + 1);
          if (valid & (3u << q)) {
            const float *corner[4] = {v[VI(r, c)], v[VI(r, c + 1)], v[VI(r + 1, c)],
                                      v[VI(r + 1, c + 1)]};
            for (int k = 0; k < 4; k++) box_grow(ref->lo, ref->hi, corner[k], corner[k]);
          }
        }
      uint32_t id = by * G->blocks_x + bx;
      G->tri_valid[id] = valid;
      G->edge_live[id] = live;
      G->triangles += (size_t)__builtin_popcount(valid);
      if (!valid) continue;
      ref_finish(ref);
      ref->tri = id;
      box_grow(G->lo, G->hi, ref->lo, ref->hi);
      n++;
    }
  if (n) {
    G->pad = pad_of(G->lo, G->hi);
    if (!build_tree(refs, n, 1, threads, G->pad, &G->nodes, &G->node_count, &G->depth)) {
      free(refs);
      bvh_grid_free(G);
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory for the BVH of a %ux%u image",
                          size, size);
    }
    for (size_t i = 0; i < n; i++) G->blocks[i] = refs[i].tri;
  }
  free(refs);
  *out = G;
  return GF_OK;
}

void bvh_grid_free(bvh_grid *G) {
  if (!G) return;
  free(G->nodes);
  free(G->blocks);
  free(G->tri_valid);
  free(G->edge_live);
  free(G);
}

size_t bvh_grid_memory(const bvh_grid *G) {
  size_t nb = (size_t)G->blocks_x * G->blocks_y;
  return sizeof *G + G->node_count * sizeof(bvh_node) + nb * (4 + 4 + 8);
}

size_t bvh_grid_scratch_size(const bvh_grid *G, int count) {
  return (size_t)(G->depth + 2) * (size_t)(count > 0 ? count : 1);
}

int bvh_grid_reaches(const bvh_grid *G, const float org[3], const float inv[3], float tmax) {
  if (!G->node_count) return 0;
  float tn, tf;
  slab(&G->nodes[0], org, inv, &tn, &tf);
  if (tn < 0) tn = 0;
  if (tf > tmax) tf = tmax;
  return tn <= tf;
}

static inline bvh_v4f vneg(bvh_v4f a) {
  const bvh_v4i sign = {INT32_MIN, INT32_MIN, INT32_MIN, INT32_MIN};
  return (bvh_v4f)((bvh_v4i)a ^ sign);
}

/* Lanes whose sign bit is set. */
static inline unsigned vsigns(bvh_v4i m) {
#if defined(__SSE__)
  return (unsigned)_mm_movemask_ps((__m128)m);
#else
  return (m[0] < 0 ? 1u : 0u) | (m[1] < 0 ? 2u : 0u) | (m[2] < 0 ? 4u : 0u) |
         (m[3] < 0 ? 8u : 0u);
#endif
}

/* A lane with an edge function exactly zero: the block's valid triangles
 * through the scalar test (and its double fallback), as the reference does. */
static void grid_lane_scalar(const bvh_grid *G, bvh_fan *f, int g, int l, uint32_t block) {
  rt_ray r;
  memcpy(r.org, f->org, sizeof r.org);
  r.kx = f->kx;
  r.ky = f->ky;
  r.kz = f->kz;
  r.sx = f->sx[g][l];
  r.sy = f->sy[g][l];
  r.sz = f->sz[g][l];
  const uint32_t bx = block % G->blocks_x, by = block / G->blocks_x, m = G->size - 1;
  const uint32_t valid = G->tri_valid[block];
  for (int rr = 0; rr < GB; rr++)
    for (int c = 0; c < GB; c++)
      for (int k = 0; k < 2; k++) {
        int q = 2 * (rr * GB + c) + k;
        if (!(valid & (1u << q))) continue;
        const float *p00 = grid_vertex(G, bx, by, rr, c), *p10 = grid_vertex(G, bx, by, rr, c + 1);
        const float *p01 = grid_vertex(G, bx, by, rr + 1, c);
        const float *p11 = grid_vertex(G, bx, by, rr + 1, c + 1);
        float t, u, v;
        int hit = k == 0 ? rt_intersect(&r, p00, p10, p11, 0.0f, f->tmax[g][l], &t, &u, &v)
                         : rt_intersect(&r, p00, p11, p01, 0.0f, f->tmax[g][l], &t, &u, &v);
        if (!hit) continue;
        int32_t id = (int32_t)(2 * ((by * GB + (uint32_t)rr) * m + bx * GB + (uint32_t)c) +
                               (uint32_t)k);
        if (t < f->t[g][l] || (t == f->t[g][l] && id < f->prim[g][l])) {
          f->t[g][l] = t;
          f->b1[g][l] = u;
          f->b2[g][l] = v;
          f->prim[g][l] = id;
        }
      }
}

static void grid_leaf(const bvh_grid *G, bvh_fan *f, uint32_t block, const bvh_v4i *live) {
  const int kx = f->kx, ky = f->ky, kz = f->kz;
  const uint32_t bx = block % G->blocks_x, by = block / G->blocks_x, m = G->size - 1;
  const uint32_t valid = G->tri_valid[block];
  const uint64_t elive = G->edge_live[block];
  float vx[GV * GV], vy[GV * GV], vz[GV * GV];
#pragma GCC unroll 8
  for (int r = 0; r < GV; r++)
#pragma GCC unroll 8
    for (int c = 0; c < GV; c++) {
      const float *p = grid_vertex(G, bx, by, r, c);
      const float a[3] = {p[0] - f->org[0], p[1] - f->org[1], p[2] - f->org[2]};
      vx[VI(r, c)] = a[kx];
      vy[VI(r, c)] = a[ky];
      vz[VI(r, c)] = a[kz];
    }
  const bvh_v4f zero = {0, 0, 0, 0};
  for (int g = 0; g < BVH_FAN_GROUPS; g++) {
    const unsigned live_bits = vbits(live[g]);
    if (!live_bits) continue;
    const bvh_v4f sx = f->sx[g], sy = f->sy[g];
    bvh_v4f X[GV * GV], Y[GV * GV];
    /* The shear of rt_intersect_rel: a[kx] - sx a[kz], a[ky] - sy a[kz]. */
#pragma GCC unroll 32
    for (int v = 0; v < GV * GV; v++) {
      X[v] = vx[v] - sx * vz[v];
      Y[v] = vy[v] - sy * vz[v];
    }
    bvh_v4f E[EDGES];
    bvh_v4i z = {0, 0, 0, 0};
#pragma GCC unroll 8
    for (int r = 0; r < GV; r++)
#pragma GCC unroll 8
      for (int c = 0; c < GV; c++) {
        const int p = VI(r, c);
        if (c < GB) {
          const int q = VI(r, c + 1);
          E[EH(r, c)] = X[p] * Y[q] - Y[p] * X[q];
        }
        if (r < GB) {
          const int q = VI(r + 1, c);
          E[EV(r, c)] = X[p] * Y[q] - Y[p] * X[q];
        }
        if (r < GB && c < GB) {
          const int q = VI(r + 1, c + 1);
          E[ED(r, c)] = X[p] * Y[q] - Y[p] * X[q];
        }
      }
    /* Dead edges (both ends one point) are exactly zero and belong only to
     * masked-out triangles: look at the mask only when some edge is zero. */
#pragma GCC unroll 64
    for (int e = 0; e < EDGES; e++) z |= E[e] == zero;
    unsigned zero_bits = vbits(z) & live_bits;
    if (zero_bits) {
      z = (bvh_v4i){0, 0, 0, 0};
      for (int e = 0; e < EDGES; e++)
        if (elive & (1ull << e)) z |= E[e] == zero;
      zero_bits = vbits(z) & live_bits;
    }
    const unsigned vec_bits = live_bits & ~zero_bits;
    if (vec_bits) {
#pragma GCC unroll 8
      for (int r = 0; r < GB; r++)
#pragma GCC unroll 8
        for (int c = 0; c < GB; c++)
#pragma GCC unroll 2
          for (int k = 0; k < 2; k++) {
            const int q = 2 * (r * GB + c) + k;
            if (!(valid & (1u << q))) continue;
            /* rt_intersect_rel's U = E(C, B), V = E(A, C), W = E(B, A). */
            bvh_v4f U, V, W;
            int ia, ib, ic;
            if (k == 0) { /* (p00, p10, p11) */
              U = vneg(E[EV(r, c + 1)]);
              V = E[ED(r, c)];
              W = vneg(E[EH(r, c)]);
              ia = VI(r, c), ib = VI(r, c + 1), ic = VI(r + 1, c + 1);
            } else { /* (p00, p11, p01) */
              U = E[EH(r + 1, c)];
              V = E[EV(r, c)];
              W = vneg(E[ED(r, c)]);
              ia = VI(r, c), ib = VI(r + 1, c + 1), ic = VI(r + 1, c);
            }
            /* No zeros here: inside iff the three signs agree. */
            const bvh_v4i mixed = ((bvh_v4i)U ^ (bvh_v4i)V) | ((bvh_v4i)V ^ (bvh_v4i)W);
            const unsigned in_bits = ~vsigns(mixed) & vec_bits;
            if (!in_bits) continue;
            const bvh_v4f det = U + V + W;
            const bvh_v4f sz = f->sz[g];
            const bvh_v4f Az = sz * vz[ia];
            const bvh_v4f Bz = sz * vz[ib];
            const bvh_v4f Cz = sz * vz[ic];
            const bvh_v4f T = U * Az + V * Bz + W * Cz;
            const bvh_v4f t = T / det;
            const int32_t id =
                (int32_t)(2 * ((by * GB + (uint32_t)r) * m + bx * GB + (uint32_t)c) + (uint32_t)k);
            const bvh_v4i idv = {id, id, id, id};
            const bvh_v4i lanes = {(in_bits & 1) ? -1 : 0, (in_bits & 2) ? -1 : 0,
                                   (in_bits & 4) ? -1 : 0, (in_bits & 8) ? -1 : 0};
            const bvh_v4i hit = lanes & (det != zero) & (t > zero) & (t <= f->tmax[g]) &
                                ((t < f->t[g]) | ((t == f->t[g]) & (idv < f->prim[g])));
            if (!vbits(hit)) continue;
            f->t[g] = vsel(hit, t, f->t[g]);
            f->b1[g] = vsel(hit, V / det, f->b1[g]);
            f->b2[g] = vsel(hit, W / det, f->b2[g]);
            f->prim[g] = vseli(hit, idv, f->prim[g]);
          }
    }
    if (zero_bits)
      for (int l = 0; l < 4; l++)
        if (zero_bits & (1u << l)) grid_lane_scalar(G, f, g, l, block);
  }
}

void bvh_grid_stream_first_hit(const bvh_grid *G, bvh_fan *fans, int count, uint16_t *scratch) {
  stream_run(NULL, G, fans, count, scratch);
}
