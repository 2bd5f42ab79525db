/* Halfedge links of an indexed triangle mesh for gf-param: twins, manifold
 * and orientation checks, undirected edges and boundary loops.
 *
 * Twins are found by bucketing directed edges by their smaller endpoint (a
 * counting sort), so linking is linear in the number of faces. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "param_internal.h"

void pm_mesh_free(pm_mesh *m) {
  if (!m)
    return;
  free(m->pos);
  free(m->normals);
  free(m->colors);
  free(m->src);
  free(m->faces);
  free(m->twin);
  memset(m, 0, sizeof *m);
}

static int grow(void **p, size_t count, size_t elem) {
  void *q = realloc(*p, (count ? count : 1) * elem);
  if (!q)
    return 0;
  *p = q;
  return 1;
}

gf_status pm_mesh_reserve(pm_mesh *m, size_t nv, size_t nf, gf_error *err) {
  if (nv > GF_MESH_MAX_ELEMENTS || nf > GF_MESH_MAX_ELEMENTS)
    return gf_error_set(err, GF_ERR_LIMIT, "mesh grows beyond %zu elements",
                        (size_t)GF_MESH_MAX_ELEMENTS);
  if (nv > m->cap_v) {
    size_t c = nv + nv / 8 + 16;
    if (!grow((void **)&m->pos, 3 * c, sizeof(double)) ||
        !grow((void **)&m->src, c, sizeof(uint32_t)) ||
        (m->normals && !grow((void **)&m->normals, 3 * c, sizeof(float))) ||
        (m->colors && !grow((void **)&m->colors, 3 * c, sizeof(float))))
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
    m->cap_v = c;
  }
  if (nf > m->cap_f) {
    size_t c = nf + nf / 8 + 16;
    if (!grow((void **)&m->faces, 3 * c, sizeof(uint32_t)) ||
        (m->twin && !grow((void **)&m->twin, 3 * c, sizeof(int32_t))))
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
    m->cap_f = c;
  }
  return GF_OK;
}

uint32_t pm_mesh_add_midpoint(pm_mesh *m, uint32_t a, uint32_t b) {
  uint32_t v = m->nv++;
  for (int k = 0; k < 3; k++) {
    m->pos[3 * v + k] = 0.5 * (m->pos[3 * a + k] + m->pos[3 * b + k]);
    if (m->colors)
      m->colors[3 * v + k] = 0.5f * (m->colors[3 * a + k] + m->colors[3 * b + k]);
  }
  if (m->normals) {
    float n[3], len = 0;
    for (int k = 0; k < 3; k++) {
      n[k] = m->normals[3 * a + k] + m->normals[3 * b + k];
      len += n[k] * n[k];
    }
    len = len > 0 ? 1.0f / sqrtf(len) : 0.0f;
    for (int k = 0; k < 3; k++)
      m->normals[3 * v + k] = n[k] * len;
  }
  m->src[v] = PM_NONE;
  return v;
}

gf_status pm_mesh_link(pm_mesh *m, pm_link_issues *iss, gf_error *err) {
  memset(iss, 0, sizeof *iss);
  iss->edge_a = iss->edge_b = iss->bad_vertex = PM_NONE;
  size_t nh = 3 * (size_t)m->nf, nv = m->nv;
  free(m->twin);
  m->twin = malloc((m->cap_f > m->nf ? m->cap_f : (m->nf ? m->nf : 1)) * 3 * sizeof(int32_t));
  uint32_t *start = calloc(nv + 2, sizeof(uint32_t));
  uint32_t *bucket = malloc((nh ? nh : 1) * sizeof(uint32_t));
  uint32_t *corners = calloc(nv + 1, sizeof(uint32_t));
  if (!m->twin || !start || !bucket || !corners) {
    free(start);
    free(bucket);
    free(corners);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory linking %u faces", m->nf);
  }
  const uint32_t *F = m->faces;
  for (size_t h = 0; h < nh; h++) {
    uint32_t a = F[h], b = F[pm_next((uint32_t)h)];
    start[(a < b ? a : b) + 1]++;
    corners[a]++;
    m->twin[h] = -1;
  }
  for (size_t v = 0; v < nv; v++)
    start[v + 1] += start[v];
  {
    uint32_t *fill = malloc((nv + 1) * sizeof(uint32_t));
    if (!fill) {
      free(start);
      free(bucket);
      free(corners);
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
    }
    memcpy(fill, start, (nv + 1) * sizeof(uint32_t));
    for (size_t h = 0; h < nh; h++) {
      uint32_t a = F[h], b = F[pm_next((uint32_t)h)];
      bucket[fill[a < b ? a : b]++] = (uint32_t)h;
    }
    free(fill);
  }
  /* Within a bucket (edges of one smaller endpoint, a handful), match the
   * halfedges of each larger endpoint. */
  for (size_t v = 0; v < nv; v++) {
    for (uint32_t i = start[v]; i < start[v + 1]; i++) {
      uint32_t h = bucket[i];
      if (h == PM_NONE)
        continue;
      uint32_t a = F[h], b = F[pm_next(h)], other = a == (uint32_t)v ? b : a;
      uint32_t count = 1, mate = PM_NONE, same = 0;
      for (uint32_t j = i + 1; j < start[v + 1]; j++) {
        uint32_t g = bucket[j];
        if (g == PM_NONE)
          continue;
        uint32_t ga = F[g], gb = F[pm_next(g)], gother = ga == (uint32_t)v ? gb : ga;
        if (gother != other)
          continue;
        count++;
        if (ga == a)
          same++;
        else if (mate == PM_NONE)
          mate = g;
        bucket[j] = PM_NONE;
      }
      if (count == 2 && mate != PM_NONE) {
        m->twin[h] = (int32_t)mate;
        m->twin[mate] = (int32_t)h;
      } else if (count > 1) {
        /* Leave the faces unlinked along this edge: the caller refuses the mesh. */
        if (count > 2)
          iss->nonmanifold_edges++;
        else
          iss->inconsistent_edges++;
        if (iss->edge_a == PM_NONE) {
          iss->edge_a = a;
          iss->edge_b = b;
        }
      }
    }
  }
  free(start);
  free(bucket);
  /* A manifold vertex has all its corners in one fan. */
  uint8_t *seen = calloc(nv + 1, 1);
  if (!seen) {
    free(corners);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  }
  for (size_t h0 = 0; h0 < nh; h0++) {
    uint32_t v = F[h0];
    if (seen[v])
      continue;
    seen[v] = 1;
    uint32_t fan = 1, h = (uint32_t)h0;
    int closed = 0;
    for (;;) { /* forward: across prev(h) */
      int32_t t = m->twin[pm_prev(h)];
      if (t < 0)
        break;
      h = (uint32_t)t;
      if (h == h0) {
        closed = 1;
        break;
      }
      if (++fan > corners[v])
        break;
    }
    if (!closed) {
      h = (uint32_t)h0;
      for (;;) { /* backward: across h */
        int32_t t = m->twin[h];
        if (t < 0)
          break;
        h = pm_next((uint32_t)t);
        if (++fan > corners[v])
          break;
      }
    }
    if (fan != corners[v]) {
      iss->nonmanifold_vertices++;
      if (iss->bad_vertex == PM_NONE)
        iss->bad_vertex = v;
    }
  }
  free(seen);
  free(corners);
  return GF_OK;
}

void pm_edges_free(pm_edges *e) {
  if (!e)
    return;
  free(e->edge_of);
  free(e->edge_h);
  free(e->adj_start);
  free(e->adj_edge);
  free(e->adj_other);
  free(e->length);
  memset(e, 0, sizeof *e);
}

gf_status pm_edges_build(const pm_mesh *m, pm_edges *e, gf_error *err) {
  pm_edges_free(e);
  size_t nh = 3 * (size_t)m->nf;
  e->edge_of = malloc((nh ? nh : 1) * sizeof(uint32_t));
  e->edge_h = malloc((nh ? nh : 1) * sizeof(uint32_t));
  e->adj_start = calloc((size_t)m->nv + 2, sizeof(uint32_t));
  if (!e->edge_of || !e->edge_h || !e->adj_start)
    goto nomem;
  uint32_t count = 0;
  for (size_t h = 0; h < nh; h++) {
    int32_t t = m->twin[h];
    if (t >= 0 && (size_t)t < h) {
      e->edge_of[h] = e->edge_of[t];
      continue;
    }
    e->edge_of[h] = count;
    e->edge_h[count++] = (uint32_t)h;
  }
  e->count = count;
  e->adj_edge = malloc(2 * (size_t)(count ? count : 1) * sizeof(uint32_t));
  e->adj_other = malloc(2 * (size_t)(count ? count : 1) * sizeof(uint32_t));
  e->length = malloc((size_t)(count ? count : 1) * sizeof(double));
  if (!e->adj_edge || !e->adj_other || !e->length)
    goto nomem;
  for (uint32_t i = 0; i < count; i++) {
    uint32_t h = e->edge_h[i], a = m->faces[h], b = m->faces[pm_next(h)];
    e->adj_start[a + 1]++;
    e->adj_start[b + 1]++;
    const double *p = m->pos + 3 * (size_t)a, *q = m->pos + 3 * (size_t)b;
    double dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
    e->length[i] = sqrt(dx * dx + dy * dy + dz * dz);
  }
  for (uint32_t v = 0; v < m->nv; v++)
    e->adj_start[v + 1] += e->adj_start[v];
  {
    uint32_t *fill = malloc(((size_t)m->nv + 1) * sizeof(uint32_t));
    if (!fill)
      goto nomem;
    memcpy(fill, e->adj_start, ((size_t)m->nv + 1) * sizeof(uint32_t));
    for (uint32_t i = 0; i < count; i++) {
      uint32_t h = e->edge_h[i], a = m->faces[h], b = m->faces[pm_next(h)];
      e->adj_edge[fill[a]] = i;
      e->adj_other[fill[a]++] = b;
      e->adj_edge[fill[b]] = i;
      e->adj_other[fill[b]++] = a;
    }
    free(fill);
  }
  return GF_OK;
nomem:
  pm_edges_free(e);
  return gf_error_set(err, GF_ERR_NOMEM, "out of memory for the edges of %u faces", m->nf);
}

size_t pm_boundary_loops(const pm_mesh *m) {
  size_t nh = 3 * (size_t)m->nf, loops = 0;
  uint8_t *done = calloc(nh ? nh : 1, 1);
  if (!done)
    return 0;
  for (size_t h0 = 0; h0 < nh; h0++) {
    if (m->twin[h0] >= 0 || done[h0])
      continue;
    loops++;
    uint32_t h = (uint32_t)h0;
    for (size_t guard = 0; guard <= nh && !done[h]; guard++) {
      done[h] = 1;
      /* the boundary halfedge leaving the target of h */
      uint32_t g = pm_next(h);
      while (m->twin[g] >= 0)
        g = pm_next((uint32_t)m->twin[g]);
      h = g;
    }
  }
  free(done);
  return loops;
}
