/* Connectivity of an indexed triangle mesh (gf/mesh.h): edges, fans,
 * components, boundary loops, Euler characteristic and genus.
 *
 * Everything is derived from one sorted table of face edges. Fans are found
 * by a union-find over face corners (two corners of one vertex join when
 * their faces share a manifold edge at that vertex), so a pinched vertex has
 * two fans and is non-manifold. Boundary loops join boundary edges through
 * the fans they end in, which is independent of winding: meshes with
 * inconsistently wound faces still get the right loop count. */
#include <assert.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "gf/mesh.h"

typedef struct half {
  uint64_t key; /* lo << 32 | hi */
  uint32_t face;
  uint8_t forward; /* 1 when the face runs lo -> hi */
  uint8_t corner;  /* the corner the edge starts at, within the face */
} half;

static int cmp_half(const void *a, const void *b) {
  const half *x = a, *y = b;
  if (x->key != y->key)
    return x->key < y->key ? -1 : 1;
  if (x->face != y->face)
    return x->face < y->face ? -1 : 1;
  return (int)x->corner - (int)y->corner;
}

static int face_valid(const gf_mesh *m, size_t f) {
  const uint32_t *t = m->faces + 3 * f;
  return t[0] < m->vertex_count && t[1] < m->vertex_count && t[2] < m->vertex_count;
}

static int face_repeats(const uint32_t *t) {
  return t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
}

/* Position of vertex v within face t, or -1. */
static int corner_of(const uint32_t *t, uint32_t v) {
  for (int k = 0; k < 3; k++)
    if (t[k] == v)
      return k;
  return -1;
}

/* The end of the run of halves sharing h[i]'s edge. */
static size_t edge_end(const half *h, size_t nh, size_t i) {
  size_t j = i + 1;
  while (j < nh && h[j].key == h[i].key)
    j++;
  return j;
}

void gf_topology_free(gf_topology *t) {
  if (!t)
    return;
  free(t->components);
  free(t->face_component);
  free(t);
}

/* The working arrays of one gf_mesh_topology call. */
typedef struct topo_work {
  const gf_mesh *m;
  size_t nf, nv, nh;
  half *h;                  /* sorted face edges */
  uint32_t *corner_parent;  /* union-find over corners: fans */
  uint32_t *vparent;        /* union-find over vertices: components */
  uint32_t *bparent;        /* union-find over boundary halves: loops */
  uint32_t *fan_first;      /* per fan root: its first boundary half */
  unsigned char *used;      /* per vertex: referenced by a valid face */
  uint32_t *face_component; /* per face */
  gf_component *comps;
  size_t nc;
} topo_work;

/* The face edges of every valid face, sorted; the vertices' classes joined. */
static void collect_edges(topo_work *w, gf_topology *t, int *repeated) {
  const gf_mesh *m = w->m;
  size_t nh = 0;
  for (size_t f = 0; f < w->nf; f++) {
    if (!face_valid(m, f))
      continue;
    t->faces++;
    const uint32_t *tri = m->faces + 3 * f;
    if (face_repeats(tri))
      *repeated = 1;
    for (int k = 0; k < 3; k++) {
      uint32_t a = tri[k], b = tri[(k + 1) % 3];
      w->used[a] = 1;
      if (a == b)
        continue;
      uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
      w->h[nh].key = (uint64_t)lo << 32 | hi;
      w->h[nh].face = (uint32_t)f;
      w->h[nh].forward = a == lo;
      w->h[nh].corner = (uint8_t)k;
      nh++;
    }
  }
  assert(nh <= 3 * w->nf);
  w->nh = nh;
  qsort(w->h, nh, sizeof *w->h, cmp_half);

  for (size_t i = 0; i < 3 * w->nf; i++)
    w->corner_parent[i] = (uint32_t)i;
  for (size_t v = 0; v < w->nv; v++)
    w->vparent[v] = (uint32_t)v;
  for (size_t f = 0; f < w->nf; f++) {
    if (!face_valid(m, f))
      continue;
    const uint32_t *tri = m->faces + 3 * f;
    gf_uf_union_low(w->vparent, tri[0], tri[1]);
    gf_uf_union_low(w->vparent, tri[0], tri[2]);
  }
}

/* Counts edges by kind and joins the corners of faces across manifold edges. */
static void classify_edges(topo_work *w, gf_topology *t) {
  const half *h = w->h;
  for (size_t i = 0; i < w->nh;) {
    size_t j = edge_end(h, w->nh, i);
    t->edges++;
    if (j - i == 1) {
      t->boundary_edges++;
    } else if (j - i == 2) {
      if (h[i].forward == h[i + 1].forward)
        t->inconsistent_edges++;
      /* Join the corners at both endpoints: the two faces continue one fan. */
      uint32_t lo = (uint32_t)(h[i].key >> 32), hi = (uint32_t)h[i].key;
      const uint32_t *t0 = w->m->faces + 3 * (size_t)h[i].face;
      const uint32_t *t1 = w->m->faces + 3 * (size_t)h[i + 1].face;
      uint32_t f0 = h[i].face, f1 = h[i + 1].face;
      gf_uf_union_low(w->corner_parent, 3 * f0 + (uint32_t)corner_of(t0, lo),
                      3 * f1 + (uint32_t)corner_of(t1, lo));
      gf_uf_union_low(w->corner_parent, 3 * f0 + (uint32_t)corner_of(t0, hi),
                      3 * f1 + (uint32_t)corner_of(t1, hi));
    } else {
      t->nonmanifold_edges++;
    }
    i = j;
  }
}

/* Calls fan(ctx, face, vertex) once for every fan: a corner that is its own
 * root (a vertex repeated within one face contributes one corner only). */
static void for_each_fan(topo_work *w, void (*fan)(void *, size_t, uint32_t), void *ctx) {
  for (size_t f = 0; f < w->nf; f++) {
    if (!face_valid(w->m, f))
      continue;
    const uint32_t *tri = w->m->faces + 3 * f;
    for (int k = 0; k < 3; k++) {
      uint32_t c = (uint32_t)(3 * f + (size_t)k);
      if (corner_of(tri, tri[k]) == k && gf_uf_find(w->corner_parent, c) == c)
        fan(ctx, f, tri[k]);
    }
  }
}

typedef struct fan_count {
  uint32_t *fans; /* per vertex */
  size_t nonmanifold_vertices;
  const uint32_t *face_component; /* NULL: no attribution */
  int *comp_nonmanifold;
} fan_count;

static void count_fan(void *ctx, size_t f, uint32_t v) {
  fan_count *c = ctx;
  if (++c->fans[v] == 2) {
    c->nonmanifold_vertices++;
    if (c->comp_nonmanifold)
      c->comp_nonmanifold[c->face_component[f]] = 1;
  }
}

/* Boundary loops: boundary edges joined through the fan at each end. */
static void join_boundary_loops(topo_work *w) {
  const half *h = w->h;
  for (size_t i = 0; i < 3 * w->nf; i++)
    w->fan_first[i] = UINT32_MAX;
  size_t nb = 0;
  for (size_t i = 0; i < w->nh;) {
    size_t j = edge_end(h, w->nh, i);
    if (j - i == 1) {
      uint32_t id = (uint32_t)nb++;
      w->bparent[id] = id;
      const uint32_t *tri = w->m->faces + 3 * (size_t)h[i].face;
      uint32_t ends[2] = {(uint32_t)(h[i].key >> 32), (uint32_t)h[i].key};
      for (int e = 0; e < 2; e++) {
        uint32_t fan =
            gf_uf_find(w->corner_parent, 3 * h[i].face + (uint32_t)corner_of(tri, ends[e]));
        if (w->fan_first[fan] == UINT32_MAX)
          w->fan_first[fan] = id;
        else
          gf_uf_union_low(w->bparent, w->fan_first[fan], id);
      }
    }
    i = j;
  }
}

/* Components, numbered by their smallest vertex: counts, area, loops,
 * manifoldness, Euler characteristic and genus. */
static gf_status build_components(topo_work *w, gf_error *err) {
  const gf_mesh *m = w->m;
  size_t nv = w->nv, nf = w->nf;
  gf_status status = GF_OK;
  uint32_t *comp_of_root = malloc((nv + 1) * sizeof *comp_of_root);
  int *comp_nonmanifold = NULL;
  fan_count fc = {calloc(nv + 1, sizeof *fc.fans), 0, w->face_component, NULL};
  if (!comp_of_root || !fc.fans)
    goto nomem;
  size_t nc = 0;
  for (size_t v = 0; v < nv; v++)
    comp_of_root[v] = UINT32_MAX;
  for (size_t v = 0; v < nv; v++) {
    if (!w->used[v])
      continue;
    uint32_t r = gf_uf_find(w->vparent, (uint32_t)v);
    if (comp_of_root[r] == UINT32_MAX)
      comp_of_root[r] = (uint32_t)nc++;
  }
  w->comps = calloc(nc + 1, sizeof *w->comps);
  comp_nonmanifold = calloc(nc + 1, sizeof *comp_nonmanifold);
  if (!w->comps || !comp_nonmanifold)
    goto nomem;
  w->nc = nc;
  gf_component *comps = w->comps;
  for (size_t v = 0; v < nv; v++)
    if (w->used[v])
      comps[comp_of_root[gf_uf_find(w->vparent, (uint32_t)v)]].vertices++;
  for (size_t f = 0; f < nf; f++) {
    if (!face_valid(m, f)) {
      w->face_component[f] = UINT32_MAX;
      continue;
    }
    const uint32_t *tri = m->faces + 3 * f;
    uint32_t c = comp_of_root[gf_uf_find(w->vparent, tri[0])];
    w->face_component[f] = c;
    comps[c].faces++;
    if (face_repeats(tri))
      comp_nonmanifold[c] = 1;
    double area = gf_tri_area(m->positions + 3 * (size_t)tri[0], m->positions + 3 * (size_t)tri[1],
                              m->positions + 3 * (size_t)tri[2]);
    if (area == area)
      comps[c].area += area;
  }
  size_t nbi = 0;
  for (size_t i = 0; i < w->nh;) {
    size_t j = edge_end(w->h, w->nh, i);
    uint32_t c = w->face_component[w->h[i].face];
    comps[c].edges++;
    if (j - i > 2)
      comp_nonmanifold[c] = 1;
    if (j - i == 1) {
      uint32_t id = (uint32_t)nbi++;
      if (gf_uf_find(w->bparent, id) == id)
        comps[c].boundary_loops++;
    }
    i = j;
  }
  /* Non-manifold vertices, attributed to their component. */
  fc.comp_nonmanifold = comp_nonmanifold;
  for_each_fan(w, count_fan, &fc);
  for (size_t c = 0; c < nc; c++) {
    gf_component *k = &comps[c];
    k->euler = (long)k->vertices - (long)k->edges + (long)k->faces;
    k->manifold = !comp_nonmanifold[c];
    long twice = 2 - k->euler - (long)k->boundary_loops;
    k->genus = (k->manifold && twice >= 0 && twice % 2 == 0) ? twice / 2 : -1;
  }
  goto done;
nomem:
  status = gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
done:
  free(fc.fans);
  free(comp_nonmanifold);
  free(comp_of_root);
  return status;
}

/* Largest first; the permutation is applied to face_component too. Ties
 * keep the order of first appearance, so the numbering is deterministic. */
static gf_status sort_components(topo_work *w, gf_error *err) {
  size_t nc = w->nc;
  gf_component *comps = w->comps;
  uint32_t *order = malloc((nc + 1) * sizeof *order);
  uint32_t *rank = malloc((nc + 1) * sizeof *rank); /* old index -> new index */
  gf_component *sorted = malloc((nc + 1) * sizeof *sorted);
  if (!order || !rank || !sorted) {
    free(order), free(rank), free(sorted);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
  }
  for (size_t c = 0; c < nc; c++)
    order[c] = (uint32_t)c;
  /* Stable insertion by index: sort indices by (faces desc, index asc). */
  for (size_t a = 1; a < nc; a++) {
    uint32_t x = order[a];
    size_t b = a;
    while (b > 0 && comps[order[b - 1]].faces < comps[x].faces) {
      order[b] = order[b - 1];
      b--;
    }
    order[b] = x;
  }
  for (size_t c = 0; c < nc; c++) {
    sorted[c] = comps[order[c]];
    rank[order[c]] = (uint32_t)c;
  }
  for (size_t f = 0; f < w->nf; f++)
    if (w->face_component[f] != UINT32_MAX)
      w->face_component[f] = rank[w->face_component[f]];
  free(order);
  free(rank);
  free(w->comps);
  w->comps = sorted;
  return GF_OK;
}

gf_status gf_mesh_topology(const gf_mesh *m, gf_topology **out, gf_error *err) {
  *out = NULL;
  size_t nf = m->face_count, nv = m->vertex_count;
  if (nf > GF_MESH_MAX_ELEMENTS || nv > GF_MESH_MAX_ELEMENTS)
    return gf_error_set(err, GF_ERR_LIMIT, "mesh too large for topology");
  gf_status status = GF_OK;
  topo_work w = {m, nf, nv, 0, NULL, NULL, NULL, NULL, NULL, NULL, NULL, NULL, 0};
  fan_count fc = {NULL, 0, NULL, NULL};
  gf_topology *t = calloc(1, sizeof *t);
  w.h = malloc((3 * nf + 1) * sizeof *w.h);
  w.corner_parent = malloc((3 * nf + 1) * sizeof *w.corner_parent);
  w.vparent = malloc((nv + 1) * sizeof *w.vparent);
  w.bparent = malloc((3 * nf + 1) * sizeof *w.bparent); /* per boundary half */
  w.fan_first = malloc((3 * nf + 1) * sizeof *w.fan_first);
  w.used = calloc(nv + 1, 1);
  w.face_component = malloc((nf + 1) * sizeof *w.face_component);
  fc.fans = calloc(nv + 1, sizeof *fc.fans);
  if (!t || !w.h || !w.corner_parent || !w.vparent || !w.bparent || !w.fan_first || !w.used ||
      !w.face_component || !fc.fans) {
    status = gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
    goto fail;
  }
  int repeated = 0;
  collect_edges(&w, t, &repeated);
  classify_edges(&w, t);
  for_each_fan(&w, count_fan, &fc);
  join_boundary_loops(&w);
  if ((status = build_components(&w, err)) || (status = sort_components(&w, err)))
    goto fail;

  for (size_t v = 0; v < nv; v++)
    t->vertices += w.used[v];
  t->nonmanifold_vertices = fc.nonmanifold_vertices;
  t->euler = (long)t->vertices - (long)t->edges + (long)t->faces;
  t->manifold = !t->nonmanifold_edges && !t->nonmanifold_vertices && !repeated;
  t->oriented = t->inconsistent_edges == 0;
  t->component_count = w.nc;
  t->components = w.comps;
  t->face_component = w.face_component;
  w.comps = NULL;
  w.face_component = NULL;
  long genus = 0;
  for (size_t c = 0; c < t->component_count; c++) {
    t->boundary_loops += t->components[c].boundary_loops;
    if (t->components[c].genus < 0)
      genus = -1;
    if (genus >= 0)
      genus += t->components[c].genus;
  }
  t->genus = t->manifold ? genus : -1;
  *out = t;
  t = NULL;
fail:
  free(w.h), free(w.corner_parent), free(w.vparent), free(w.bparent), free(w.fan_first);
  free(w.used), free(w.face_component), free(w.comps), free(fc.fans);
  gf_topology_free(t);
  return status;
}

gf_status gf_mesh_extract_component(const gf_mesh *m, const gf_topology *topo, size_t index,
                                    gf_mesh **out, uint32_t **vertex_map, gf_error *err) {
  *out = NULL;
  if (vertex_map)
    *vertex_map = NULL;
  if (index >= topo->component_count)
    return gf_error_set(err, GF_ERR_ARGUMENT, "component %zu does not exist (%zu components)",
                        index, topo->component_count);
  size_t nf = topo->components[index].faces, nv = topo->components[index].vertices;
  unsigned attr = (m->uv ? GF_MESH_UV : 0) | (m->normals ? GF_MESH_NORMAL : 0) |
                  (m->colors ? GF_MESH_COLOR : 0);
  uint32_t *remap = malloc((m->vertex_count + 1) * sizeof *remap);
  uint32_t *back = malloc((nv + 1) * sizeof *back);
  if (!remap || !back) {
    free(remap), free(back);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  }
  gf_mesh *r = NULL;
  gf_status s = gf_mesh_create(nv, nf, attr, &r, err);
  if (s) {
    free(remap), free(back);
    return s;
  }
  for (size_t v = 0; v < m->vertex_count; v++)
    remap[v] = UINT32_MAX;
  size_t cv = 0, cf = 0;
  for (size_t f = 0; f < m->face_count; f++) {
    if (topo->face_component[f] != index)
      continue;
    for (int k = 0; k < 3; k++) {
      uint32_t v = m->faces[3 * f + (size_t)k];
      if (remap[v] == UINT32_MAX) {
        remap[v] = (uint32_t)cv;
        back[cv] = v;
        memcpy(r->positions + 3 * cv, m->positions + 3 * (size_t)v, 3 * sizeof(double));
        if (m->uv)
          memcpy(r->uv + 2 * cv, m->uv + 2 * (size_t)v, 2 * sizeof(double));
        if (m->normals)
          memcpy(r->normals + 3 * cv, m->normals + 3 * (size_t)v, 3 * sizeof(float));
        if (m->colors)
          memcpy(r->colors + 3 * cv, m->colors + 3 * (size_t)v, 3 * sizeof(float));
        cv++;
      }
      r->faces[3 * cf + (size_t)k] = remap[v];
    }
    cf++;
  }
  free(remap);
  if (vertex_map)
    *vertex_map = back;
  else
    free(back);
  *out = r;
  return GF_OK;
}
