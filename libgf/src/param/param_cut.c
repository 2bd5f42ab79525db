/* The cut graph that opens a surface into one disk (gf-param).
 *
 * - A disk is not cut.
 * - A closed genus-0 surface is cut along the shortest path between two far
 *   vertices (a double sweep of Dijkstra: the vertex farthest from vertex 0,
 *   then the vertex farthest from that one). Its two sides become the
 *   square's bottom+right and top+left halves (formats/mesh-uv.md).
 * - Anything else (genus g >= 1, or several boundary loops) follows Erickson
 *   and Har-Peled, "Optimally cutting a surface into a disk" (2004): the edges
 *   that a spanning tree of the dual graph does not cross, pruned of dangling
 *   edges, form a cut graph. The dual tree is a maximum spanning tree under
 *   the weight d(u) + d(v) + |uv|, d the distance from the sources of a
 *   shortest-path tree T whose edges the dual tree never crosses when it can
 *   avoid it. With one root this is the greedy system of loops of Erickson
 *   and Whittlesey (2005): 2g shortest loops through the root. With boundary
 *   loops, every boundary vertex is a source, so that handle loops and the
 *   paths joining the boundary loops run where the boundaries are closest.
 *   Closed surfaces try a few roots (farthest-point samples) and keep the
 *   shortest cut.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "param_internal.h"

/* Wedges at cut-graph nodes sharper than this are opened (pm_cut_smooth). */
#define PM_MIN_WEDGE 1.5707963267948966

/* ---- Dijkstra ------------------------------------------------------------ */

typedef struct heap_item {
  double d;
  uint32_t v;
} heap_item;

typedef struct heap {
  heap_item *a;
  size_t n, cap;
} heap;

static int item_less(heap_item x, heap_item y) {
  return x.d < y.d || (x.d == y.d && x.v < y.v);
}

static int heap_push(heap *h, double d, uint32_t v) {
  if (h->n == h->cap) {
    size_t c = h->cap ? 2 * h->cap : 1024;
    heap_item *a = realloc(h->a, c * sizeof *a);
    if (!a)
      return 0;
    h->a = a;
    h->cap = c;
  }
  size_t i = h->n++;
  heap_item it = {d, v};
  while (i > 0) {
    size_t p = (i - 1) / 2;
    if (!item_less(it, h->a[p]))
      break;
    h->a[i] = h->a[p];
    i = p;
  }
  h->a[i] = it;
  return 1;
}

static heap_item heap_pop(heap *h) {
  heap_item top = h->a[0], last = h->a[--h->n];
  size_t i = 0;
  for (;;) {
    size_t c = 2 * i + 1;
    if (c >= h->n)
      break;
    if (c + 1 < h->n && item_less(h->a[c + 1], h->a[c]))
      c++;
    if (!item_less(h->a[c], last))
      break;
    h->a[i] = h->a[c];
    i = c;
  }
  if (h->n)
    h->a[i] = last;
  return top;
}

/* Distances from the vertices with src[v] != 0 (or from `root` when src is
 * NULL); parent[v] is the tree edge towards the sources or PM_NONE. */
static int dijkstra(const pm_mesh *m, const pm_edges *e, const uint8_t *src, uint32_t root,
                    double *dist, uint32_t *parent) {
  heap h = {0};
  for (uint32_t v = 0; v < m->nv; v++) {
    dist[v] = INFINITY;
    parent[v] = PM_NONE;
  }
  int ok = 1;
  if (src) {
    for (uint32_t v = 0; v < m->nv && ok; v++)
      if (src[v]) {
        dist[v] = 0;
        ok = heap_push(&h, 0, v);
      }
  } else {
    dist[root] = 0;
    ok = heap_push(&h, 0, root);
  }
  while (ok && h.n) {
    heap_item it = heap_pop(&h);
    if (it.d > dist[it.v])
      continue;
    for (uint32_t i = e->adj_start[it.v]; i < e->adj_start[it.v + 1]; i++) {
      uint32_t w = e->adj_other[i], ed = e->adj_edge[i];
      double nd = it.d + e->length[ed];
      if (nd < dist[w]) {
        dist[w] = nd;
        parent[w] = ed;
        if (!heap_push(&h, nd, w))
          ok = 0;
      }
    }
  }
  free(h.a);
  return ok;
}

static uint32_t farthest(const pm_mesh *m, const double *dist) {
  uint32_t best = 0;
  for (uint32_t v = 1; v < m->nv; v++)
    if (dist[v] > dist[best] && isfinite(dist[v]))
      best = v;
  return best;
}

/* ---- Union-find over faces ------------------------------------------------ */

static uint32_t uf_find(uint32_t *p, uint32_t x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

typedef struct arc {
  double w;
  uint32_t e;
} arc;

static int arc_cmp(const void *pa, const void *pb) {
  const arc *a = pa, *b = pb;
  if (a->w > b->w)
    return -1; /* heaviest first */
  if (a->w < b->w)
    return 1;
  return a->e < b->e ? -1 : a->e > b->e;
}

/* Edges uncrossed by the maximum dual spanning tree, pruned; cut[e] = 1 for
 * the interior ones. Returns 0 when out of memory. */
static int dual_tree_cut(const pm_mesh *m, const pm_edges *e, const double *dist,
                         const uint32_t *parent, uint8_t *cut) {
  uint32_t E = e->count, nf = m->nf;
  arc *arcs = malloc((size_t)(E ? E : 1) * sizeof *arcs);
  uint32_t *uf = malloc((size_t)(nf ? nf : 1) * sizeof *uf);
  uint8_t *is_tree = calloc(E ? E : 1, 1);
  uint8_t *keep = calloc(E ? E : 1, 1);
  uint32_t *deg = calloc((size_t)m->nv + 1, sizeof *deg);
  uint32_t *stack = malloc(((size_t)m->nv + 1) * sizeof *stack);
  int ok = arcs && uf && is_tree && keep && deg && stack;
  if (ok) {
    for (uint32_t v = 0; v < m->nv; v++)
      if (parent[v] != PM_NONE)
        is_tree[parent[v]] = 1;
    size_t na = 0;
    for (uint32_t i = 0; i < E; i++) {
      uint32_t h = e->edge_h[i];
      keep[i] = 1;
      if (m->twin[h] < 0)
        continue;
      uint32_t a = m->faces[h], b = m->faces[pm_next(h)];
      arcs[na].w = is_tree[i] ? -INFINITY : dist[a] + dist[b] + e->length[i];
      arcs[na++].e = i;
    }
    qsort(arcs, na, sizeof *arcs, arc_cmp);
    for (uint32_t f = 0; f < nf; f++)
      uf[f] = f;
    for (size_t k = 0; k < na; k++) {
      uint32_t h = e->edge_h[arcs[k].e];
      uint32_t f1 = uf_find(uf, h / 3), f2 = uf_find(uf, (uint32_t)m->twin[h] / 3);
      if (f1 == f2)
        continue;
      uf[f1 < f2 ? f2 : f1] = f1 < f2 ? f1 : f2;
      keep[arcs[k].e] = 0; /* crossed by the dual tree: glued */
    }
    /* Prune dangling edges: boundary edges form cycles and stay. */
    for (uint32_t i = 0; i < E; i++)
      if (keep[i]) {
        uint32_t h = e->edge_h[i];
        deg[m->faces[h]]++;
        deg[m->faces[pm_next(h)]]++;
      }
    size_t top = 0;
    for (uint32_t v = 0; v < m->nv; v++)
      if (deg[v] == 1)
        stack[top++] = v;
    while (top) {
      uint32_t v = stack[--top];
      if (deg[v] != 1)
        continue;
      for (uint32_t i = e->adj_start[v]; i < e->adj_start[v + 1]; i++) {
        uint32_t ed = e->adj_edge[i];
        if (!keep[ed])
          continue;
        keep[ed] = 0;
        deg[v]--;
        uint32_t w = e->adj_other[i];
        if (--deg[w] == 1)
          stack[top++] = w;
        break;
      }
    }
    for (uint32_t i = 0; i < E; i++)
      cut[i] = keep[i] && m->twin[e->edge_h[i]] >= 0;
  }
  free(arcs);
  free(uf);
  free(is_tree);
  free(keep);
  free(deg);
  free(stack);
  return ok;
}

/* Splits work edge `ed` at its midpoint (both faces), then relinks. */
gf_status pm_split_work_edge(pm_mesh *m, pm_edges *e, uint32_t ed, gf_error *err) {
  gf_status s = pm_mesh_reserve(m, (size_t)m->nv + 1, (size_t)m->nf + 2, err);
  if (s)
    return s;
  uint32_t h = e->edge_h[ed];
  int32_t t = m->twin[h];
  uint32_t a = m->faces[h], b = m->faces[pm_next(h)];
  uint32_t mid = pm_mesh_add_midpoint(m, a, b);
  uint32_t c = m->faces[pm_prev(h)];
  /* face of h: (a, b, c) -> (a, mid, c) and (mid, b, c) */
  m->faces[pm_next(h)] = mid;
  uint32_t nf = m->nf++;
  m->faces[3 * nf] = mid;
  m->faces[3 * nf + 1] = b;
  m->faces[3 * nf + 2] = c;
  if (t >= 0) {
    uint32_t d = m->faces[pm_prev((uint32_t)t)];
    /* face of t: (b, a, d) -> (b, mid, d) and (mid, a, d) */
    m->faces[pm_next((uint32_t)t)] = mid;
    nf = m->nf++;
    m->faces[3 * nf] = mid;
    m->faces[3 * nf + 1] = a;
    m->faces[3 * nf + 2] = d;
  }
  pm_link_issues iss;
  s = pm_mesh_link(m, &iss, err);
  if (!s)
    s = pm_edges_build(m, e, err);
  return s;
}

static gf_status path_cut(pm_mesh *m, pm_edges *e, pm_cut *cut, gf_error *err) {
  for (int attempt = 0;; attempt++) {
    double *dist = malloc(((size_t)m->nv + 1) * sizeof *dist);
    uint32_t *parent = malloc(((size_t)m->nv + 1) * sizeof *parent);
    if (!dist || !parent || !dijkstra(m, e, NULL, 0, dist, parent)) {
      free(dist);
      free(parent);
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
    }
    uint32_t a = farthest(m, dist);
    dijkstra(m, e, NULL, a, dist, parent);
    uint32_t b = farthest(m, dist);
    size_t hops = 0;
    for (uint32_t v = b; parent[v] != PM_NONE; hops++) {
      uint32_t ed = parent[v], h = e->edge_h[ed];
      uint32_t x = m->faces[h], y = m->faces[pm_next(h)];
      v = x == v ? y : x;
    }
    if (hops >= 2 || attempt >= 3 || b == a) {
      memset(cut->cut, 0, e->count);
      cut->path_start = a;
      for (uint32_t v = b; parent[v] != PM_NONE;) {
        uint32_t ed = parent[v], h = e->edge_h[ed];
        uint32_t x = m->faces[h], y = m->faces[pm_next(h)];
        cut->cut[ed] = 1;
        v = x == v ? y : x;
      }
      free(dist);
      free(parent);
      if (hops < 2)
        return gf_error_set(err, GF_ERR_INVALID,
                            "closed mesh of %u vertices is too small to cut into a square", m->nv);
      return GF_OK;
    }
    /* The two farthest vertices are neighbours (a tetrahedron): split the
     * edge between them so that the path has two edges. */
    uint32_t ed = parent[b];
    free(dist);
    free(parent);
    gf_status s = pm_split_work_edge(m, e, ed, err);
    if (s)
      return s;
    uint8_t *c = realloc(cut->cut, e->count ? e->count : 1);
    if (!c)
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
    cut->cut = c;
  }
}

static double cut_length(const pm_edges *e, const uint8_t *cut) {
  double s = 0;
  for (uint32_t i = 0; i < e->count; i++)
    if (cut[i])
      s += e->length[i];
  return s;
}

static gf_status general_cut(const pm_mesh *m, const pm_edges *e, size_t loops, pm_cut *cut,
                             gf_error *err) {
  size_t nv = (size_t)m->nv + 1;
  double *dist = malloc(nv * sizeof *dist), *sample = malloc(nv * sizeof *sample);
  uint32_t *parent = malloc(nv * sizeof *parent);
  uint8_t *src = NULL, *trial = malloc(e->count ? e->count : 1);
  gf_status s = GF_OK;
  if (!dist || !sample || !parent || !trial)
    goto nomem;
  if (loops > 0) {
    src = calloc(nv, 1);
    if (!src)
      goto nomem;
    for (uint32_t i = 0; i < e->count; i++) {
      uint32_t h = e->edge_h[i];
      if (m->twin[h] < 0)
        src[m->faces[h]] = src[m->faces[pm_next(h)]] = 1;
    }
    if (!dijkstra(m, e, src, 0, dist, parent) || !dual_tree_cut(m, e, dist, parent, cut->cut))
      goto nomem;
  } else {
    /* Roots by farthest-point sampling from vertex 0; keep the shortest cut. */
    enum { ROOTS = 4 };
    if (!dijkstra(m, e, NULL, 0, sample, parent))
      goto nomem;
    double best = INFINITY;
    for (int r = 0; r < ROOTS; r++) {
      uint32_t root = farthest(m, sample);
      if (!dijkstra(m, e, NULL, root, dist, parent))
        goto nomem;
      if (!dual_tree_cut(m, e, dist, parent, trial))
        goto nomem;
      double len = cut_length(e, trial);
      if (len < best) {
        best = len;
        memcpy(cut->cut, trial, e->count);
      }
      for (uint32_t v = 0; v < m->nv; v++)
        if (dist[v] < sample[v])
          sample[v] = dist[v];
    }
  }
  goto done;
nomem:
  s = gf_error_set(err, GF_ERR_NOMEM, "out of memory choosing the cut of %u faces", m->nf);
done:
  free(dist);
  free(sample);
  free(parent);
  free(src);
  free(trial);
  return s;
}

gf_status pm_cut_choose(pm_mesh *m, pm_edges *e, long genus, size_t loops, pm_cut *cut,
                        gf_error *err) {
  memset(cut, 0, sizeof *cut);
  cut->path_start = PM_NONE;
  cut->cut = calloc(e->count ? e->count : 1, 1);
  if (!cut->cut)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  gf_status s = GF_OK;
  if (genus == 0 && loops == 1) {
    /* a disk: nothing to cut */
  } else if (genus == 0 && loops == 0) {
    s = path_cut(m, e, cut, err);
  } else {
    s = general_cut(m, e, loops, cut, err);
    if (!s)
      pm_cut_smooth(m, e, cut, PM_MIN_WEDGE);
  }
  if (s)
    return s;
  for (uint32_t i = 0; i < e->count; i++)
    if (cut->cut[i])
      cut->cut_edges++;
  cut->cut_length = cut_length(e, cut->cut);
  return GF_OK;
}

void pm_cut_free(pm_cut *cut) {
  if (!cut)
    return;
  free(cut->cut);
  cut->cut = NULL;
}

/* Cut augmentation (Gu, Gortler and Hoppe 2002, section 3.2): the shortest
 * path from `v` to the current cut graph or boundary joins the cut, so that
 * the disk's border reaches into the region the map compresses most. */
gf_status pm_cut_augment(const pm_mesh *m, const pm_edges *e, pm_cut *cut, uint32_t v,
                         gf_error *err) {
  size_t nv = (size_t)m->nv + 1;
  uint8_t *src = calloc(nv, 1);
  double *dist = malloc(nv * sizeof *dist);
  uint32_t *parent = malloc(nv * sizeof *parent);
  if (!src || !dist || !parent) {
    free(src);
    free(dist);
    free(parent);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  }
  int any = 0;
  for (uint32_t i = 0; i < e->count; i++) {
    uint32_t h = e->edge_h[i];
    if (cut->cut[i] || m->twin[h] < 0) {
      src[m->faces[h]] = src[m->faces[pm_next(h)]] = 1;
      any = 1;
    }
  }
  gf_status s = GF_OK;
  if (!any || src[v]) {
    s = gf_error_set(err, GF_ERR_INTERNAL, "nothing to augment the cut from");
  } else if (!dijkstra(m, e, src, 0, dist, parent)) {
    s = gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  } else {
    for (uint32_t x = v; !src[x] && parent[x] != PM_NONE;) {
      uint32_t ed = parent[x], h = e->edge_h[ed];
      uint32_t a = m->faces[h], b = m->faces[pm_next(h)];
      if (!cut->cut[ed]) {
        cut->cut[ed] = 1;
        cut->cut_edges++;
        cut->cut_length += e->length[ed];
      }
      x = a == x ? b : a;
    }
    pm_cut_smooth(m, e, cut, PM_MIN_WEDGE);
  }
  free(src);
  free(dist);
  free(parent);
  return s;
}

static double angle_at(const pm_mesh *m, uint32_t h) {
  /* the angle of h's face at the source of h */
  const double *o = m->pos + 3 * (size_t)m->faces[h];
  const double *a = m->pos + 3 * (size_t)m->faces[pm_next(h)];
  const double *b = m->pos + 3 * (size_t)m->faces[pm_prev(h)];
  double u[3], v[3];
  for (int k = 0; k < 3; k++)
    u[k] = a[k] - o[k], v[k] = b[k] - o[k];
  double x = u[1] * v[2] - u[2] * v[1], y = u[2] * v[0] - u[0] * v[2],
         z = u[0] * v[1] - u[1] * v[0];
  return atan2(sqrt(x * x + y * y + z * z), u[0] * v[0] + u[1] * v[1] + u[2] * v[2]);
}

/* Opens sharp wedges at the cut graph's nodes. A wedge of angle theta between
 * two cut (or boundary) edges at a node lands on the square's straight
 * border at angle pi, which a harmonic map pays for with a power-law
 * compression r^(2 pi / theta) around the node: two branches leaving a node
 * at 30 degrees make triangles of area 1e-20. When such a wedge is a single
 * triangle (X, a, c), sliding the branch X-c across it to a-c moves the
 * branching point to a, where the branches are wider apart; the cut stays a
 * cut graph (the disk gains and loses the same ear). The same slide zips two
 * branches that run side by side with one strip of triangles between them
 * (a strip whose vertices are all on the cut would lie flat on one side of
 * the square), and a path a-X-c with a triangle (X, a, c) on its inner side
 * becomes a-c. Nodes keep degree >= 2, so no branch comes loose, and an edge
 * a move uncuts is never cut again, so the process ends. */
/* Tries the slide at the wedge that starts at the blocked halfedge h0 (from
 * X); returns 1 and fills touched[0..*nt) when it moved the cut. */
static int try_slide(const pm_mesh *m, const pm_edges *e, pm_cut *cut, double min_angle,
                     uint32_t *deg, const uint8_t *bnd, uint8_t *frozen, uint32_t h0,
                     uint32_t *touched, int *nt) {
  uint32_t X = m->faces[h0];
  uint32_t ea = e->edge_of[h0];
  if (!(cut->cut[ea] || m->twin[h0] < 0))
    return 0;
  /* The wedge that starts at the blocked edge X-a: corners hs[0..j]. */
  uint32_t hs[4];
  int j = 0, ok = 0;
  double theta = 0;
  hs[0] = h0;
  for (;;) {
    theta += angle_at(m, hs[j]);
    uint32_t p = pm_prev(hs[j]);
    if (cut->cut[e->edge_of[p]] || m->twin[p] < 0) {
      ok = 1;
      break;
    }
    if (j == 3)
      break;
    hs[j + 1] = (uint32_t)m->twin[p];
    j++;
  }
  if (!ok)
    return 0;
  uint32_t ec = e->edge_of[pm_prev(hs[j])];
  uint32_t a = m->faces[pm_next(hs[0])], c = m->faces[pm_prev(hs[j])];
  /* The outer path a = t0, t1, ..., tj, c must be free to take the cut. */
  for (int i = 0; i <= j && ok; i++) {
    uint32_t o = pm_next(hs[i]), oe = e->edge_of[o];
    if (cut->cut[oe] || frozen[oe] || m->twin[o] < 0)
      ok = 0;
    if (i > 0) {
      uint32_t t = m->faces[o];
      if (deg[t] || bnd[t])
        ok = 0;
    }
  }
  if (!ok)
    return 0;
  /* Zip a sharp wedge, or one that opens onto a strip of triangles whose
   * vertices are all on the cut: two branches running side by side. */
  int strip = 1;
  for (int i = 0; i <= j && strip; i++) {
    uint32_t d = m->faces[pm_prev((uint32_t)m->twin[pm_next(hs[i])])];
    strip = deg[d] || bnd[d];
  }
  if (!strip && (j > 0 || theta >= min_angle))
    return 0;
  double added = 0;
  for (int i = 0; i <= j; i++)
    added += e->length[e->edge_of[pm_next(hs[i])]];
  if (deg[X] >= 3 || bnd[X]) {
    uint32_t move, stay;
    if (cut->cut[ec])
      move = ec, stay = a; /* X-c becomes a-...-c: the node moves to a */
    else if (cut->cut[ea])
      move = ea, stay = c;
    else
      return 0;
    cut->cut[move] = 0;
    frozen[move] = 1;
    cut->cut_length += added - e->length[move];
    cut->cut_edges += (size_t)j;
    deg[X]--;
    deg[stay]++;
  } else if (j == 0 && deg[X] == 2 && cut->cut[ea] && cut->cut[ec]) {
    /* a-X-c becomes a-c: the path no longer passes X */
    cut->cut[ea] = cut->cut[ec] = 0;
    frozen[ea] = frozen[ec] = 1;
    cut->cut_length += added - e->length[ea] - e->length[ec];
    cut->cut_edges--;
    deg[X] = 0;
  } else {
    return 0;
  }
  *nt = 0;
  touched[(*nt)++] = X;
  touched[(*nt)++] = a;
  touched[(*nt)++] = c;
  for (int i = 0; i <= j; i++) {
    uint32_t o = pm_next(hs[i]);
    cut->cut[e->edge_of[o]] = 1;
    if (i > 0) {
      deg[m->faces[o]] += 2;
      touched[(*nt)++] = m->faces[o];
    }
    touched[(*nt)++] = m->faces[pm_prev((uint32_t)m->twin[o])];
  }
  return 1;
}

void pm_cut_smooth(const pm_mesh *m, const pm_edges *e, pm_cut *cut, double min_angle) {
  size_t nh = 3 * (size_t)m->nf, nv = m->nv;
  uint32_t *deg = calloc(nv + 1, sizeof *deg);
  uint8_t *bnd = calloc(nv + 1, 1);
  uint8_t *frozen = calloc((size_t)e->count + 1, 1); /* uncut by a move: never cut again */
  uint32_t *cstart = calloc(nv + 2, sizeof *cstart);
  uint32_t *corners = malloc((nh ? nh : 1) * sizeof *corners);
  uint32_t *queue = malloc((nv + 1) * sizeof *queue);
  uint8_t *queued = calloc(nv + 1, 1);
  if (!deg || !bnd || !frozen || !cstart || !corners || !queue || !queued)
    goto done;
  for (uint32_t i = 0; i < e->count; i++) {
    uint32_t h = e->edge_h[i], a = m->faces[h], b = m->faces[pm_next(h)];
    if (cut->cut[i])
      deg[a]++, deg[b]++;
    if (m->twin[h] < 0)
      bnd[a] = bnd[b] = 1;
  }
  for (size_t h = 0; h < nh; h++)
    cstart[m->faces[h] + 1]++;
  for (size_t v = 0; v < nv; v++)
    cstart[v + 1] += cstart[v];
  {
    uint32_t *fill = malloc((nv + 1) * sizeof *fill);
    if (!fill)
      goto done;
    memcpy(fill, cstart, (nv + 1) * sizeof *fill);
    for (size_t h = 0; h < nh; h++)
      corners[fill[m->faces[h]]++] = (uint32_t)h;
    free(fill);
  }
  /* A FIFO ring of vertices to examine: every cut vertex first, then the
   * vertices around each move (the next wedge of a strip is one of them). */
  size_t head = 0, count = 0;
  for (uint32_t v = 0; v < nv; v++)
    if (deg[v]) {
      queue[(head + count++) % (nv + 1)] = v;
      queued[v] = 1;
    }
  uint32_t touched[16];
  while (count) {
    uint32_t X = queue[head];
    head = (head + 1) % (nv + 1);
    count--;
    queued[X] = 0;
    if (!deg[X])
      continue;
    for (uint32_t k = cstart[X]; k < cstart[X + 1]; k++) {
      int nt = 0;
      if (!try_slide(m, e, cut, min_angle, deg, bnd, frozen, corners[k], touched, &nt))
        continue;
      for (int i = 0; i < nt; i++) {
        uint32_t v = touched[i];
        if (!queued[v] && count < nv + 1) {
          queue[(head + count++) % (nv + 1)] = v;
          queued[v] = 1;
        }
      }
      break; /* X is queued again: its wedges changed */
    }
  }
done:
  free(deg);
  free(bnd);
  free(frozen);
  free(cstart);
  free(corners);
  free(queue);
  free(queued);
}
