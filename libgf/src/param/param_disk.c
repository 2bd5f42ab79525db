/* Cutting the work mesh open along its cut graph (gf-param): one disk vertex
 * per wedge, the fan of corners around a vertex between two edges that are
 * cut or on the boundary. A vertex on k cut edges and no boundary becomes k
 * copies (one when k = 0); a boundary vertex on k cut edges becomes k + 1.
 * Every copy keeps the work vertex's position, so the seam's two sides carry
 * bitwise identical positions. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "param_internal.h"

static int blocked(const pm_mesh *m, const pm_edges *e, const pm_cut *c, uint32_t h) {
  return m->twin[h] < 0 || c->cut[e->edge_of[h]];
}

static double corner_angle(const pm_mesh *m, uint32_t h) {
  const double *o = m->pos + 3 * (size_t)m->faces[h];
  const double *a = m->pos + 3 * (size_t)m->faces[pm_next(h)];
  const double *b = m->pos + 3 * (size_t)m->faces[pm_prev(h)];
  double u[3], v[3], x[3];
  for (int k = 0; k < 3; k++) {
    u[k] = a[k] - o[k];
    v[k] = b[k] - o[k];
  }
  x[0] = u[1] * v[2] - u[2] * v[1];
  x[1] = u[2] * v[0] - u[0] * v[2];
  x[2] = u[0] * v[1] - u[1] * v[0];
  return atan2(sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]),
               u[0] * v[0] + u[1] * v[1] + u[2] * v[2]);
}

void pm_disk_free(pm_disk *d) {
  if (!d)
    return;
  pm_mesh_free(&d->mesh);
  free(d->work_vertex);
  free(d->border);
  free(d->bvert);
  free(d->angle);
  free(d->is_cut);
  free(d->cut_degree);
  memset(d, 0, sizeof *d);
}

gf_status pm_disk_build(const pm_mesh *m, const pm_edges *e, const pm_cut *cut, pm_disk *d,
                        gf_error *err) {
  memset(d, 0, sizeof *d);
  size_t nh = 3 * (size_t)m->nf;
  uint32_t *wedge = malloc((nh ? nh : 1) * sizeof *wedge);
  uint32_t *cstart = calloc((size_t)m->nv + 2, sizeof *cstart);
  uint32_t *corners = malloc((nh ? nh : 1) * sizeof *corners);
  double *wangle = NULL;
  gf_status s = GF_OK;
  if (!wedge || !cstart || !corners)
    goto nomem;
  for (size_t h = 0; h < nh; h++) {
    wedge[h] = PM_NONE;
    cstart[m->faces[h] + 1]++;
  }
  for (uint32_t v = 0; v < m->nv; v++)
    cstart[v + 1] += cstart[v];
  {
    uint32_t *fill = malloc(((size_t)m->nv + 1) * sizeof *fill);
    if (!fill)
      goto nomem;
    memcpy(fill, cstart, ((size_t)m->nv + 1) * sizeof *fill);
    for (size_t h = 0; h < nh; h++)
      corners[fill[m->faces[h]]++] = (uint32_t)h;
    free(fill);
  }
  /* Wedges, numbered vertex by vertex so that the order is deterministic. */
  uint32_t nw = 0;
  for (uint32_t v = 0; v < m->nv; v++) {
    for (uint32_t i = cstart[v]; i < cstart[v + 1]; i++) {
      uint32_t h = corners[i];
      if (wedge[h] != PM_NONE)
        continue;
      uint32_t g = h; /* walk back (across g itself) to the wedge's first corner */
      for (size_t guard = 0; guard < nh; guard++) {
        if (blocked(m, e, cut, g))
          break;
        uint32_t g2 = pm_next((uint32_t)m->twin[g]);
        if (g2 == h)
          break;
        g = g2;
      }
      uint32_t cur = g;
      for (size_t guard = 0; guard < nh; guard++) {
        wedge[cur] = nw;
        uint32_t p = pm_prev(cur);
        if (blocked(m, e, cut, p))
          break;
        cur = (uint32_t)m->twin[p];
        if (cur == g)
          break;
      }
      nw++;
    }
  }
  /* The disk mesh. */
  pm_mesh *dm = &d->mesh;
  if (m->normals)
    dm->normals = malloc(1);
  if (m->colors)
    dm->colors = malloc(1);
  if ((m->normals && !dm->normals) || (m->colors && !dm->colors))
    goto nomem;
  s = pm_mesh_reserve(dm, nw, m->nf, err);
  if (s)
    goto fail;
  d->work_vertex = malloc(((size_t)nw + 1) * sizeof *d->work_vertex);
  wangle = calloc((size_t)nw + 1, sizeof *wangle);
  if (!d->work_vertex || !wangle)
    goto nomem;
  dm->nv = nw;
  dm->nf = m->nf;
  for (size_t h = 0; h < nh; h++) {
    uint32_t w = wedge[h], v = m->faces[h];
    dm->faces[h] = w;
    d->work_vertex[w] = v;
    wangle[w] += corner_angle(m, (uint32_t)h);
  }
  for (uint32_t w = 0; w < nw; w++) {
    uint32_t v = d->work_vertex[w];
    memcpy(dm->pos + 3 * (size_t)w, m->pos + 3 * (size_t)v, 3 * sizeof(double));
    if (dm->normals)
      memcpy(dm->normals + 3 * (size_t)w, m->normals + 3 * (size_t)v, 12);
    if (dm->colors)
      memcpy(dm->colors + 3 * (size_t)w, m->colors + 3 * (size_t)v, 12);
    dm->src[w] = m->src[v];
  }
  /* The border loop. */
  size_t nb = 0;
  uint32_t first = PM_NONE;
  for (size_t h = 0; h < nh; h++)
    if (blocked(m, e, cut, (uint32_t)h)) {
      if (first == PM_NONE)
        first = (uint32_t)h;
      nb++;
    }
  d->border = malloc((nb ? nb : 1) * sizeof *d->border);
  d->bvert = malloc((nb ? nb : 1) * sizeof *d->bvert);
  d->angle = malloc((nb ? nb : 1) * sizeof *d->angle);
  d->is_cut = malloc(nb ? nb : 1);
  d->cut_degree = calloc((size_t)m->nv + 1, sizeof *d->cut_degree);
  if (!d->border || !d->bvert || !d->angle || !d->is_cut || !d->cut_degree)
    goto nomem;
  size_t count = 0;
  if (first != PM_NONE) {
    uint32_t h = first;
    do {
      if (count == nb)
        break;
      d->border[count] = h;
      d->bvert[count] = wedge[h];
      d->angle[count] = wangle[wedge[h]];
      d->is_cut[count] = m->twin[h] >= 0;
      count++;
      uint32_t g = pm_next(h);
      for (size_t guard = 0; guard < nh && !blocked(m, e, cut, g); guard++)
        g = pm_next((uint32_t)m->twin[g]);
      h = g;
    } while (h != first);
    if (h != first)
      count = 0;
  }
  for (uint32_t i = 0; i < e->count; i++) {
    uint32_t h = e->edge_h[i];
    if (blocked(m, e, cut, h)) {
      d->cut_degree[m->faces[h]]++;
      d->cut_degree[m->faces[pm_next(h)]]++;
    }
  }
  d->border_count = (uint32_t)count;
  /* One disk: one border loop holding every border halfedge, and chi = 1. */
  {
    size_t interior = 0;
    for (size_t h = 0; h < nh; h++)
      if (!blocked(m, e, cut, (uint32_t)h))
        interior++;
    long chi = (long)nw - (long)(interior / 2 + nb) + (long)m->nf;
    if (count != nb || nb < 3 || chi != 1) {
      s = gf_error_set(err, GF_ERR_INTERNAL,
                       "cutting did not give one disk (%zu of %zu border edges in one loop, "
                       "Euler characteristic %ld)",
                       count, nb, chi);
      goto fail;
    }
  }
  {
    pm_link_issues iss;
    s = pm_mesh_link(dm, &iss, err);
    if (s)
      goto fail;
  }
  goto done;
nomem:
  s = gf_error_set(err, GF_ERR_NOMEM, "out of memory cutting %u faces open", m->nf);
fail:
  pm_disk_free(d);
done:
  free(wedge);
  free(cstart);
  free(corners);
  free(wangle);
  return s;
}
