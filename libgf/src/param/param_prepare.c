/* The first step of gf_param_build: check the input mesh, pick the connected
 * component to map, copy it into the work mesh and link its halfedges, then
 * read its topology (Euler characteristic, genus, boundary loops). Every
 * defect an untrusted mesh can have ends here as a GF_ERR_INVALID naming the
 * input's own vertex or face indices. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "param_internal.h"

static gf_status check_input(const gf_mesh *in, gf_error *err) {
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
  return GF_OK;
}

/* Components through shared vertices, each named by its lowest vertex
 * (uf[]); *best is the one with the most faces, ties to the one used first. */
typedef struct components {
  uint32_t *uf;
  uint32_t *fsize;  /* faces per root */
  uint32_t *ffirst; /* first face per root */
  size_t count;
  uint32_t best;
} components;

static void components_free(components *c) {
  free(c->uf);
  free(c->fsize);
  free(c->ffirst);
}

static gf_status components_find(const gf_mesh *in, components *c, gf_error *err) {
  size_t nv = in->vertex_count, nf = in->face_count;
  memset(c, 0, sizeof *c);
  c->uf = malloc((nv + 1) * sizeof *c->uf);
  c->fsize = calloc(nv + 1, sizeof *c->fsize);
  c->ffirst = malloc((nv + 1) * sizeof *c->ffirst);
  if (!c->uf || !c->fsize || !c->ffirst) {
    components_free(c);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory checking %zu faces", nf);
  }
  for (size_t v = 0; v < nv; v++)
    c->uf[v] = (uint32_t)v, c->ffirst[v] = PM_NONE;
  for (size_t f = 0; f < nf; f++) {
    const uint32_t *F = in->faces + 3 * f;
    for (int k = 1; k < 3; k++)
      gf_uf_union_low(c->uf, F[0], F[k]);
  }
  c->best = PM_NONE;
  for (size_t f = 0; f < nf; f++) {
    uint32_t r = gf_uf_find(c->uf, in->faces[3 * f]);
    if (c->fsize[r]++ == 0) {
      c->count++;
      c->ffirst[r] = (uint32_t)f;
    }
  }
  for (size_t v = 0; v < nv; v++) {
    if (c->uf[v] != v || !c->fsize[v])
      continue;
    uint32_t b = c->best;
    if (b == PM_NONE || c->fsize[v] > c->fsize[b] ||
        (c->fsize[v] == c->fsize[b] && c->ffirst[v] < c->ffirst[b]))
      c->best = (uint32_t)v;
  }
  return GF_OK;
}

/* The work mesh: the component's faces in order, vertices by first use. */
static gf_status copy_component(const gf_mesh *in, components *c, pm_mesh *w, gf_error *err) {
  size_t nv = in->vertex_count, nf = in->face_count;
  uint32_t *map = malloc((nv + 1) * sizeof *map);
  if (!map)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory checking %zu faces", nf);
  for (size_t v = 0; v < nv; v++)
    map[v] = PM_NONE;
  if (in->normals)
    w->normals = malloc(1);
  if (in->colors)
    w->colors = malloc(1);
  gf_status s = pm_mesh_reserve(w, nv, c->fsize[c->best], err);
  if (s)
    goto done;
  for (size_t f = 0; f < nf; f++) {
    const uint32_t *F = in->faces + 3 * f;
    if (gf_uf_find(c->uf, F[0]) != c->best)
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
done:
  free(map);
  return s;
}

/* Squared diagonal of the work mesh's bounding box. */
static double bbox_diag2(const pm_mesh *w) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t v = 0; v < w->nv; v++)
    for (int k = 0; k < 3; k++) {
      lo[k] = fmin(lo[k], w->pos[3 * (size_t)v + k]);
      hi[k] = fmax(hi[k], w->pos[3 * (size_t)v + k]);
    }
  double d2 = 0;
  for (int k = 0; k < 3; k++)
    d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  return d2;
}

double pm_bbox_diagonal(const pm_mesh *w) { return sqrt(bbox_diag2(w)); }

double pm_face_area(const pm_mesh *m, uint32_t f) {
  const uint32_t *F = m->faces + 3 * (size_t)f;
  return gf_tri_area(m->pos + 3 * (size_t)F[0], m->pos + 3 * (size_t)F[1],
                     m->pos + 3 * (size_t)F[2]);
}

/* Zero-area faces, relative to the component's bounding box. */
static gf_status check_areas(const gf_mesh *in, components *c, const pm_mesh *w, gf_error *err) {
  double d2 = bbox_diag2(w);
  size_t zero = 0, first = 0;
  for (uint32_t f = 0; f < w->nf; f++)
    if (pm_face_area(w, f) <= 1e-12 * d2) {
      if (!zero++)
        first = f;
    }
  if (!zero)
    return GF_OK;
  /* name the face by its index in the input */
  size_t seen = 0, fi = 0;
  for (size_t f = 0; f < in->face_count; f++)
    if (gf_uf_find(c->uf, in->faces[3 * f]) == c->best && seen++ == first) {
      fi = f;
      break;
    }
  return gf_error_set(err, GF_ERR_INVALID, "%zu faces have zero area (the first is face %zu)", zero,
                      fi);
}

static gf_status inconsistent(const pm_mesh *w, const pm_link_issues *iss, gf_error *err) {
  return gf_error_set(err, GF_ERR_INVALID,
                      "faces are wound inconsistently across %zu edges (the first joins "
                      "vertices %u and %u): orient them consistently",
                      iss->inconsistent_edges, w->src[iss->edge_a], w->src[iss->edge_b]);
}

static gf_status link_manifold(pm_mesh *w, gf_error *err) {
  pm_link_issues iss;
  gf_status s = pm_mesh_link(w, &iss, err);
  if (s)
    return s;
  /* An edge two faces use in one direction also breaks the vertex fans
   * around it: report the winding first, the vertex count would be moot. */
  if (iss.inconsistent_edges && !iss.nonmanifold_edges)
    return inconsistent(w, &iss, err);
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
    return gf_error_set(err, GF_ERR_INVALID, "not manifold: %s", what);
  }
  if (iss.inconsistent_edges)
    return inconsistent(w, &iss, err);
  return GF_OK;
}

/* Euler characteristic, genus and boundary loops; a disk gets the four
 * border vertices its corners need by splitting its longest border edges. */
static gf_status topology(pm_mesh *w, pm_edges *e, gf_param_report *r, gf_error *err) {
  gf_status s = pm_edges_build(w, e, err);
  if (s)
    return s;
  size_t loops = pm_boundary_loops(w);
  long chi = (long)w->nv - (long)e->count + (long)w->nf;
  long twice_g = 2 - chi - (long)loops;
  if (twice_g < 0 || twice_g % 2)
    return gf_error_set(err, GF_ERR_INTERNAL, "Euler characteristic %ld with %zu boundary loops",
                        chi, loops);
  r->euler = chi;
  r->genus = twice_g / 2;
  r->boundary_loops = loops;
  while (r->genus == 0 && loops == 1) {
    size_t nb = 0;
    uint32_t longest = PM_NONE;
    for (uint32_t i = 0; i < e->count; i++)
      if (w->twin[e->edge_h[i]] < 0) {
        nb++;
        if (longest == PM_NONE || e->length[i] > e->length[longest])
          longest = i;
      }
    if (nb >= 4)
      break;
    s = pm_split_work_edge(w, e, longest, err);
    if (s)
      return s;
  }
  return GF_OK;
}

gf_status pm_prepare(const gf_mesh *in, int keep_largest, pm_mesh *w, pm_edges *e,
                     gf_param_report *r, gf_error *err) {
  components c;
  gf_status s = check_input(in, err);
  if (s)
    return s;
  s = components_find(in, &c, err);
  if (s)
    return s;
  r->input_components = c.count;
  if (c.count > 1 && !keep_largest) {
    s = gf_error_set(err, GF_ERR_INVALID,
                     "the mesh has %zu connected components (the largest has %u of %zu faces); "
                     "gf-param maps one: keep the largest or split the mesh",
                     c.count, c.fsize[c.best], in->face_count);
    goto done;
  }
  s = copy_component(in, &c, w, err);
  if (s)
    goto done;
  r->vertices = w->nv;
  r->faces = w->nf;
  s = check_areas(in, &c, w, err);
  if (!s)
    s = link_manifold(w, err);
  if (!s)
    s = topology(w, e, r, err);
done:
  components_free(&c);
  return s;
}
