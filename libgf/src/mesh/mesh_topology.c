/* Connectivity of an indexed triangle mesh (gf/mesh.h): edges, fans,
 * components, boundary loops, Euler characteristic and genus.
 *
 * Everything is derived from one sorted table of face edges. Fans are found
 * by a union-find over face corners (two corners of one vertex join when
 * their faces share a manifold edge at that vertex), so a pinched vertex has
 * two fans and is non-manifold. Boundary loops join boundary edges through
 * the fans they end in, which is independent of winding: meshes with
 * inconsistently wound faces still get the right loop count. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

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

static uint32_t uf_find(uint32_t *p, uint32_t x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

static void uf_union(uint32_t *p, uint32_t a, uint32_t b) {
  a = uf_find(p, a);
  b = uf_find(p, b);
  if (a == b)
    return;
  if (a < b)
    p[b] = a;
  else
    p[a] = b;
}

static int face_valid(const gf_mesh *m, size_t f) {
  const uint32_t *t = m->faces + 3 * f;
  return t[0] < m->vertex_count && t[1] < m->vertex_count && t[2] < m->vertex_count;
}

/* Position of vertex v within face t, or -1. */
static int corner_of(const uint32_t *t, uint32_t v) {
  for (int k = 0; k < 3; k++)
    if (t[k] == v)
      return k;
  return -1;
}

void gf_topology_free(gf_topology *t) {
  if (!t)
    return;
  free(t->components);
  free(t->face_component);
  free(t);
}

gf_status gf_mesh_topology(const gf_mesh *m, gf_topology **out, gf_error *err) {
  *out = NULL;
  size_t nf = m->face_count, nv = m->vertex_count;
  if (nf > GF_MESH_MAX_ELEMENTS || nv > GF_MESH_MAX_ELEMENTS)
    return gf_error_set(err, GF_ERR_LIMIT, "mesh too large for topology");
  gf_topology *t = calloc(1, sizeof *t);
  half *h = malloc((3 * nf + 1) * sizeof *h);
  uint32_t *corner_parent = malloc((3 * nf + 1) * sizeof *corner_parent);
  uint32_t *vparent = malloc((nv + 1) * sizeof *vparent);
  uint32_t *bparent = malloc((3 * nf + 1) * sizeof *bparent); /* per boundary half */
  uint32_t *fan_first = malloc((3 * nf + 1) * sizeof *fan_first);
  unsigned char *used = calloc(nv + 1, 1);
  uint32_t *face_component = malloc((nf + 1) * sizeof *face_component);
  if (!t || !h || !corner_parent || !vparent || !bparent || !fan_first || !used ||
      !face_component) {
    free(h), free(corner_parent), free(vparent), free(bparent), free(fan_first), free(used);
    free(face_component), free(t);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
  }
  gf_status status = GF_OK;
  size_t nh = 0, valid_faces = 0;
  int repeated = 0;
  for (size_t f = 0; f < nf; f++) {
    if (!face_valid(m, f))
      continue;
    valid_faces++;
    const uint32_t *tri = m->faces + 3 * f;
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0])
      repeated = 1;
    for (int k = 0; k < 3; k++) {
      uint32_t a = tri[k], b = tri[(k + 1) % 3];
      used[a] = 1;
      if (a == b)
        continue;
      uint32_t lo = a < b ? a : b, hi = a < b ? b : a;
      h[nh].key = (uint64_t)lo << 32 | hi;
      h[nh].face = (uint32_t)f;
      h[nh].forward = a == lo;
      h[nh].corner = (uint8_t)k;
      nh++;
    }
  }
  qsort(h, nh, sizeof *h, cmp_half);

  for (size_t i = 0; i < 3 * nf; i++)
    corner_parent[i] = (uint32_t)i;
  for (size_t v = 0; v < nv; v++)
    vparent[v] = (uint32_t)v;
  for (size_t f = 0; f < nf; f++) {
    if (!face_valid(m, f))
      continue;
    const uint32_t *tri = m->faces + 3 * f;
    uf_union(vparent, tri[0], tri[1]);
    uf_union(vparent, tri[0], tri[2]);
  }

  size_t edges = 0, boundary = 0, nonmanifold_edges = 0;
  size_t inconsistent = 0;
  for (size_t i = 0; i < nh;) {
    size_t j = i + 1;
    while (j < nh && h[j].key == h[i].key)
      j++;
    size_t count = j - i;
    edges++;
    if (count == 1) {
      boundary++;
    } else if (count == 2) {
      if (h[i].forward == h[i + 1].forward)
        inconsistent++;
      /* Join the corners at both endpoints: the two faces continue one fan. */
      uint32_t lo = (uint32_t)(h[i].key >> 32), hi = (uint32_t)h[i].key;
      const uint32_t *t0 = m->faces + 3 * (size_t)h[i].face;
      const uint32_t *t1 = m->faces + 3 * (size_t)h[i + 1].face;
      uint32_t f0 = h[i].face, f1 = h[i + 1].face;
      uf_union(corner_parent, 3 * f0 + (uint32_t)corner_of(t0, lo),
               3 * f1 + (uint32_t)corner_of(t1, lo));
      uf_union(corner_parent, 3 * f0 + (uint32_t)corner_of(t0, hi),
               3 * f1 + (uint32_t)corner_of(t1, hi));
    } else {
      nonmanifold_edges++;
    }
    i = j;
  }

  /* Fans per vertex: corners that are their own root. */
  size_t nonmanifold_vertices = 0;
  uint32_t *fans = calloc(nv + 1, sizeof *fans);
  if (!fans) {
    status = gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
    goto done;
  }
  for (size_t f = 0; f < nf; f++) {
    if (!face_valid(m, f))
      continue;
    const uint32_t *tri = m->faces + 3 * f;
    for (int k = 0; k < 3; k++) {
      uint32_t c = (uint32_t)(3 * f + (size_t)k);
      /* A repeated vertex within one face contributes one corner only. */
      if (corner_of(tri, tri[k]) != k)
        continue;
      if (uf_find(corner_parent, c) == c)
        fans[tri[k]]++;
    }
  }
  for (size_t v = 0; v < nv; v++)
    if (fans[v] > 1)
      nonmanifold_vertices++;
  free(fans);

  /* Boundary loops: boundary edges joined through the fan at each end. */
  for (size_t i = 0; i < 3 * nf; i++)
    fan_first[i] = UINT32_MAX;
  size_t nb = 0;
  for (size_t i = 0; i < nh;) {
    size_t j = i + 1;
    while (j < nh && h[j].key == h[i].key)
      j++;
    if (j - i == 1) {
      uint32_t id = (uint32_t)nb++;
      bparent[id] = id;
      const uint32_t *tri = m->faces + 3 * (size_t)h[i].face;
      uint32_t ends[2] = {(uint32_t)(h[i].key >> 32), (uint32_t)h[i].key};
      for (int e = 0; e < 2; e++) {
        uint32_t fan = uf_find(corner_parent, 3 * h[i].face + (uint32_t)corner_of(tri, ends[e]));
        if (fan_first[fan] == UINT32_MAX)
          fan_first[fan] = id;
        else
          uf_union(bparent, fan_first[fan], id);
      }
    }
    i = j;
  }

  /* Components, numbered by their smallest vertex, then sorted by size. */
  uint32_t *comp_of_root = malloc((nv + 1) * sizeof *comp_of_root);
  if (!comp_of_root) {
    status = gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
    goto done;
  }
  size_t nc = 0;
  for (size_t v = 0; v < nv; v++)
    comp_of_root[v] = UINT32_MAX;
  for (size_t v = 0; v < nv; v++) {
    if (!used[v])
      continue;
    uint32_t r = uf_find(vparent, (uint32_t)v);
    if (comp_of_root[r] == UINT32_MAX)
      comp_of_root[r] = (uint32_t)nc++;
  }
  gf_component *comps = calloc(nc + 1, sizeof *comps);
  if (!comps) {
    free(comp_of_root);
    status = gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
    goto done;
  }
  int *comp_nonmanifold = calloc(nc + 1, sizeof *comp_nonmanifold);
  if (!comp_nonmanifold) {
    free(comp_of_root);
    free(comps);
    status = gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
    goto done;
  }
  for (size_t v = 0; v < nv; v++)
    if (used[v])
      comps[comp_of_root[uf_find(vparent, (uint32_t)v)]].vertices++;
  for (size_t f = 0; f < nf; f++) {
    if (!face_valid(m, f)) {
      face_component[f] = UINT32_MAX;
      continue;
    }
    const uint32_t *tri = m->faces + 3 * f;
    uint32_t c = comp_of_root[uf_find(vparent, tri[0])];
    face_component[f] = c;
    comps[c].faces++;
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0])
      comp_nonmanifold[c] = 1;
    const double *a = m->positions + 3 * (size_t)tri[0], *b = m->positions + 3 * (size_t)tri[1],
                 *p = m->positions + 3 * (size_t)tri[2];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double w[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
    double cx = u[1] * w[2] - u[2] * w[1], cy = u[2] * w[0] - u[0] * w[2],
           cz = u[0] * w[1] - u[1] * w[0];
    double area = 0.5 * sqrt(cx * cx + cy * cy + cz * cz);
    if (area == area)
      comps[c].area += area;
  }
  {
    size_t nbi = 0;
    for (size_t i = 0; i < nh;) {
      size_t j = i + 1;
      while (j < nh && h[j].key == h[i].key)
        j++;
      uint32_t c = face_component[h[i].face];
      comps[c].edges++;
      if (j - i > 2)
        comp_nonmanifold[c] = 1;
      if (j - i == 1) {
        uint32_t id = (uint32_t)nbi++;
        if (uf_find(bparent, id) == id)
          comps[c].boundary_loops++;
      }
      i = j;
    }
  }
  {
    /* Non-manifold vertices, attributed to their component. */
    uint32_t *fan_count = calloc(nv + 1, sizeof *fan_count);
    if (fan_count) {
      for (size_t f = 0; f < nf; f++) {
        if (face_component[f] == UINT32_MAX)
          continue;
        const uint32_t *tri = m->faces + 3 * f;
        for (int k = 0; k < 3; k++) {
          uint32_t cidx = (uint32_t)(3 * f + (size_t)k);
          if (corner_of(tri, tri[k]) != k)
            continue;
          if (uf_find(corner_parent, cidx) == cidx && ++fan_count[tri[k]] == 2)
            comp_nonmanifold[face_component[f]] = 1;
        }
      }
      free(fan_count);
    }
  }
  for (size_t c = 0; c < nc; c++) {
    gf_component *k = &comps[c];
    k->euler = (long)k->vertices - (long)k->edges + (long)k->faces;
    k->manifold = !comp_nonmanifold[c];
    long twice = 2 - k->euler - (long)k->boundary_loops;
    k->genus = (k->manifold && twice >= 0 && twice % 2 == 0) ? twice / 2 : -1;
  }
  /* Largest first; the permutation is applied to face_component too. Ties
   * keep the order of first appearance, so the numbering is deterministic. */
  {
    uint32_t *order = malloc((nc + 1) * sizeof *order);
    gf_component *sorted = malloc((nc + 1) * sizeof *sorted);
    if (!order || !sorted) {
      free(order), free(sorted), free(comps), free(comp_nonmanifold), free(comp_of_root);
      status = gf_error_set(err, GF_ERR_NOMEM, "out of memory computing topology");
      goto done;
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
    uint32_t *rank = comp_of_root; /* reuse: old index -> new index */
    for (size_t c = 0; c < nc; c++) {
      sorted[c] = comps[order[c]];
      rank[order[c]] = (uint32_t)c;
    }
    for (size_t f = 0; f < nf; f++)
      if (face_component[f] != UINT32_MAX)
        face_component[f] = rank[face_component[f]];
    free(order);
    free(comps);
    comps = sorted;
  }
  free(comp_nonmanifold);
  free(comp_of_root);

  size_t vertices = 0;
  for (size_t v = 0; v < nv; v++)
    vertices += used[v];
  t->vertices = vertices;
  t->edges = edges;
  t->faces = valid_faces;
  t->boundary_edges = boundary;
  t->nonmanifold_edges = nonmanifold_edges;
  t->nonmanifold_vertices = nonmanifold_vertices;
  t->euler = (long)vertices - (long)edges + (long)valid_faces;
  t->manifold = !nonmanifold_edges && !nonmanifold_vertices && !repeated;
  t->inconsistent_edges = inconsistent;
  t->oriented = inconsistent == 0;
  t->component_count = nc;
  t->components = comps;
  t->face_component = face_component;
  face_component = NULL;
  size_t loops = 0;
  long genus = 0;
  for (size_t c = 0; c < nc; c++) {
    loops += comps[c].boundary_loops;
    if (comps[c].genus < 0)
      genus = -1;
    if (genus >= 0)
      genus += comps[c].genus;
  }
  t->boundary_loops = loops;
  t->genus = t->manifold ? genus : -1;

done:
  free(h), free(corner_parent), free(vparent), free(bparent), free(fan_first), free(used);
  free(face_component);
  if (status != GF_OK) {
    gf_topology_free(t);
    return status;
  }
  *out = t;
  return GF_OK;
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
