/* glTF step 6 (mesh_read_gltf.h): primitives (and KHR_draco_mesh_compression
 * data) as triangles in world space, merged by position into the output. */
#include <assert.h>
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "mesh_read_gltf.h"

/* ---- 6. Primitives into the mesh -------------------------------------- */

void gltf_mat_mul(const double a[16], const double b[16], double out[16]) {
  double t[16];
  for (int c = 0; c < 4; c++)
    for (int rr = 0; rr < 4; rr++) {
      double s = 0;
      for (int k = 0; k < 4; k++)
        s += a[k * 4 + rr] * b[c * 4 + k];
      t[c * 4 + rr] = s;
    }
  memcpy(out, t, sizeof t);
}

void gltf_node_matrix(const gf_gltf_node *n, double m[16]) {
  if (n->has_matrix) {
    memcpy(m, n->matrix, 16 * sizeof(double));
    return;
  }
  double x = n->rotation[0], y = n->rotation[1], z = n->rotation[2], w = n->rotation[3];
  double q = sqrt(x * x + y * y + z * z + w * w);
  if (q > 0) {
    x /= q;
    y /= q;
    z /= q;
    w /= q;
  }
  double R[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                 2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                 2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
  for (int c = 0; c < 3; c++) {
    for (int rr = 0; rr < 3; rr++)
      m[c * 4 + rr] = R[c * 3 + rr] * n->scale[c];
    m[c * 4 + 3] = 0;
  }
  for (int rr = 0; rr < 3; rr++)
    m[12 + rr] = n->translation[rr];
  m[15] = 1;
}

/* Grows positions and every kept attribute together to one capacity. */
static gf_status grow_vertices(reader *r, size_t need) {
  /* Each array keeps its own capacity; they stay equal because they grow
   * together (a failed step leaves the grown ones merely larger). */
  size_t cap = r->cap_v, cap_uv = r->cap_v, cap_nrm = r->cap_v, cap_col = r->cap_v;
  gf_status st = gf_array_grow((void **)&r->pos, &cap, need, 3 * sizeof(double));
  if (!st && r->want_uv)
    st = gf_array_grow((void **)&r->uv, &cap_uv, need, 2 * sizeof(double));
  if (!st && r->want_nrm)
    st = gf_array_grow((void **)&r->nrm, &cap_nrm, need, 3 * sizeof(float));
  if (!st && r->want_col)
    st = gf_array_grow((void **)&r->col, &cap_col, need, 3 * sizeof(float));
  if (!st)
    r->cap_v = cap;
  return st;
}

static uint64_t hash_pos(const double *p) {
  uint64_t h = 1469598103934665603ull, u;
  for (int k = 0; k < 3; k++) {
    memcpy(&u, &p[k], 8);
    h = (h ^ u) * 1099511628211ull;
    h ^= h >> 29;
  }
  return h;
}

typedef struct prim_data {
  double *pos, *nrm, *uv, *col;
  size_t n;
  int col_comp;
  double *idx;
  size_t idx_count;
} prim_data;

static void prim_free(prim_data *p) {
  free(p->pos);
  free(p->nrm);
  free(p->uv);
  free(p->col);
  free(p->idx);
}

static gf_status attribute(reader *r, const char *where, const char *what, long long k, int want,
                           int want2, prim_data *p, double **out, int *comps) {
  size_t n;
  int c;
  gf_status st = gltf_read_accessor(r, k, r->max_elements, out, &n, &c);
  if (st)
    return st;
  if (c != want && c != want2)
    return gltf_fail(r, GF_ERR_FORMAT,
                     "%s.attributes.%s: accessors[%lld] has %d components, not %d", where, what, k,
                     c, want);
  if (p->n && n != p->n)
    return gltf_fail(r, GF_ERR_FORMAT,
                     "%s.attributes.%s: accessors[%lld] has %zu elements, POSITION "
                     "%zu",
                     where, what, k, n, p->n);
  p->n = n;
  if (comps)
    *comps = c;
  return GF_OK;
}

static gf_status draco_data(reader *r, const char *where, const gf_gltf_primitive *pr,
                            prim_data *p) {
  const unsigned char *bytes = NULL;
  size_t len = 0;
  char path[128];
  snprintf(path, sizeof path, "%s.extensions.KHR_draco_mesh_compression", where);
  gf_status st = gltf_view_bytes(r, pr->draco_view, path, &bytes, &len);
  if (st)
    return st;
  if (pr->draco_position < 0)
    return gltf_fail(r, GF_ERR_FORMAT, "%s.attributes: no POSITION", path);
  long long ids[4] = {pr->draco_position, pr->normal >= 0 ? pr->draco_normal : -1,
                      pr->texcoord >= 0 ? pr->draco_texcoord : -1,
                      pr->color >= 0 ? pr->draco_color : -1};
  gf_gltf_draco dd;
  st = mesh_gltf_draco_decode(bytes, len, r->name, path, ids, r->max_elements, &dd, r->err);
  if (st)
    return st;
  p->n = dd.point_count;
  p->idx_count = 3 * dd.face_count;
  float *src[4] = {dd.position, dd.normal, dd.texcoord, dd.color};
  double **dst[4] = {&p->pos, &p->nrm, &p->uv, &p->col};
  int comps[4] = {3, 3, 2, 4};
  for (int a = 0; a < 4 && !st; a++) {
    if (!src[a])
      continue;
    size_t m = p->n * (size_t)comps[a];
    *dst[a] = malloc((m ? m : 1) * sizeof(double));
    if (!*dst[a]) {
      st = gltf_nomem(r);
      break;
    }
    for (size_t i = 0; i < m; i++) {
      (*dst[a])[i] = src[a][i];
      if (!isfinite(src[a][i]))
        st = gltf_fail(r, GF_ERR_FORMAT, "%s: a decoded value is not finite", path);
    }
  }
  p->col_comp = 4;
  if (!st) {
    p->idx = malloc((p->idx_count ? p->idx_count : 1) * sizeof(double));
    if (!p->idx)
      st = gltf_nomem(r);
    for (size_t i = 0; !st && i < p->idx_count; i++)
      p->idx[i] = dd.faces[i];
  }
  /* The accessors describe the decoded data: their counts must agree. */
  if (!st && pr->position >= 0 && (size_t)pr->position < r->doc->accessor_count &&
      r->doc->accessors[pr->position].count != p->n)
    st = gltf_fail(r, GF_ERR_FORMAT, "%s: %zu decoded points, accessors[%lld].count says %zu", path,
                   p->n, pr->position, r->doc->accessors[pr->position].count);
  mesh_gltf_draco_free(&dd);
  return st;
}

/* Adds primitive `pi` of a mesh instance with world matrix m. */
/* A primitive's mode, attributes and indices, checked and read into *p (the
 * caller frees it whatever the outcome). */
static gf_status prim_load(reader *r, const char *where, const gf_gltf_primitive *pr,
                           prim_data *p) {
  if (pr->mode >= 0 && pr->mode <= 3) {
    static const char *const names[] = {"points", "lines", "line loops", "line strips"};
    return gltf_fail(r, GF_ERR_UNSUPPORTED,
                     "%s.mode: %d (%s): only triangles, strips and fans are "
                     "read",
                     where, pr->mode, names[pr->mode]);
  }
  if (pr->mode < 4 || pr->mode > 6)
    return gltf_fail(r, GF_ERR_FORMAT, "%s.mode: %d is not a glTF mode", where, pr->mode);
  if (pr->position < 0)
    return gltf_fail(r, GF_ERR_FORMAT, "%s.attributes: no POSITION", where);
  if (pr->has_draco)
    return draco_data(r, where, pr, p);
  gf_status st = attribute(r, where, "POSITION", pr->position, 3, 3, p, &p->pos, NULL);
  if (!st && pr->normal >= 0)
    st = attribute(r, where, "NORMAL", pr->normal, 3, 3, p, &p->nrm, NULL);
  if (!st && pr->texcoord >= 0)
    st = attribute(r, where, "TEXCOORD_0", pr->texcoord, 2, 2, p, &p->uv, NULL);
  if (!st && pr->color >= 0)
    st = attribute(r, where, "COLOR_0", pr->color, 3, 4, p, &p->col, &p->col_comp);
  if (st || pr->indices < 0)
    return st;
  int c;
  if ((st = gltf_read_accessor(r, pr->indices, 3 * r->max_elements, &p->idx, &p->idx_count, &c)))
    return st;
  const gf_gltf_accessor *a = &r->doc->accessors[pr->indices];
  int t = a->component_type;
  if (c != 1 || (t != 5121 && t != 5123 && t != 5125) || a->normalized)
    return gltf_fail(r, GF_ERR_FORMAT,
                     "%s.indices: accessors[%lld] is not unsigned integer "
                     "SCALAR",
                     where, pr->indices);
  return GF_OK;
}

/* The primitive's triangle count, checked against its vertices and the
 * limits. */
static gf_status prim_triangles(reader *r, const char *where, const gf_gltf_primitive *pr,
                                const prim_data *p, size_t *tris_out) {
  size_t corners = p->idx ? p->idx_count : p->n;
  if (p->idx)
    for (size_t i = 0; i < p->idx_count; i++)
      if (p->idx[i] >= (double)p->n)
        return gltf_fail(r, GF_ERR_FORMAT, "%s.indices: element %zu is %.0f, past the %zu vertices",
                         where, i, p->idx[i], p->n);
  size_t tris = pr->mode == 4 ? corners / 3 : corners >= 3 ? corners - 2 : 0;
  if (pr->mode == 4 && corners % 3)
    return gltf_fail(r, GF_ERR_FORMAT, "%s: %zu %s is not a multiple of 3", where, corners,
                     p->idx ? "indices" : "vertices");
  if (r->nv + p->n > r->max_elements || r->nf + tris > r->max_elements)
    return gltf_fail(r, GF_ERR_LIMIT, "%s: more than %zu vertices or faces", where,
                     r->max_elements);
  /* Instancing multiplies: the flattened scene is bounded by the file size
   * (--mesh reads one mesh). */
  size_t bound = r->input_size * 64 + ((size_t)1 << 20);
  if (r->nv + p->n + r->nf + tris > bound)
    return gltf_fail(r, GF_ERR_LIMIT,
                     "%s: the flattened scene exceeds %zu vertices and faces (64 per "
                     "byte of the file); pick one mesh",
                     where, bound);
  *tris_out = tris;
  return GF_OK;
}

/* What a primitive's vertices go through: the node's normal matrix and the
 * base-colour texture's uv transform. */
typedef struct prim_xform {
  double cof[9]; /* cofactors of the upper 3x3 (det * inverse transpose) */
  double det;
  double tu[6]; /* u' = tu0 u + tu2 v + tu4; v' = tu1 u + tu3 v + tu5 */
} prim_xform;

static void prim_xform_of(const reader *r, const gf_gltf_primitive *pr, const double m[16],
                          prim_xform *x) {
  double a[9] = {m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]}; /* columns */
  for (int c = 0; c < 3; c++)
    for (int rr = 0; rr < 3; rr++) {
      int c1 = (c + 1) % 3, c2 = (c + 2) % 3, r1 = (rr + 1) % 3, r2 = (rr + 2) % 3;
      x->cof[c * 3 + rr] = a[c1 * 3 + r1] * a[c2 * 3 + r2] - a[c1 * 3 + r2] * a[c2 * 3 + r1];
    }
  x->det = a[0] * x->cof[0] + a[1] * x->cof[1] + a[2] * x->cof[2];
  /* uv: the base-colour texture's KHR_texture_transform when it uses set 0. */
  static const double identity[6] = {1, 0, 0, 1, 0, 0};
  memcpy(x->tu, identity, sizeof identity);
  if (pr->material >= 0 && (size_t)pr->material < r->doc->material_count) {
    const gf_gltf_material *mt = &r->doc->materials[pr->material];
    if (mt->has_transform && mt->base_texcoord == 0) {
      double cs = cos(mt->rotation), sn = sin(mt->rotation);
      x->tu[0] = cs * mt->scale[0];
      x->tu[1] = -sn * mt->scale[0];
      x->tu[2] = sn * mt->scale[1];
      x->tu[3] = cs * mt->scale[1];
      x->tu[4] = mt->offset[0];
      x->tu[5] = mt->offset[1];
    }
  }
}

/* The position hash of this instance's vertices (first_vertex on), with
 * room for `extra` more; rebuilt when it grows or the instance changes. */
static gf_status prepare_hash(reader *r, size_t first_vertex, size_t extra) {
  size_t want_cap = 1;
  while (want_cap < 2 * (r->nv + extra - first_vertex) + 16)
    want_cap *= 2;
  if (want_cap <= r->hash_cap && r->hash_first == first_vertex)
    return GF_OK;
  if (want_cap > r->hash_cap) {
    uint32_t *h = malloc(want_cap * sizeof *h);
    if (!h)
      return gltf_nomem(r);
    free(r->hash);
    r->hash = h;
    r->hash_cap = want_cap;
  }
  uint32_t *h = r->hash;
  want_cap = r->hash_cap;
  r->hash_first = first_vertex;
  memset(h, 0xff, want_cap * sizeof *h);
  for (size_t v = first_vertex; v < r->nv; v++) {
    size_t s = hash_pos(r->pos + 3 * v) & (want_cap - 1);
    while (h[s] != UINT32_MAX)
      s = (s + 1) & (want_cap - 1);
    h[s] = (uint32_t)v;
  }
  return GF_OK;
}

/* The normal n through the normal matrix, unit length (0 when degenerate). */
static void transform_normal(const prim_xform *x, const double nn[3], float o[3]) {
  double t[3], len = 0;
  for (int rr = 0; rr < 3; rr++) {
    t[rr] = x->cof[rr] * nn[0] + x->cof[3 + rr] * nn[1] + x->cof[6 + rr] * nn[2];
    len += t[rr] * t[rr];
  }
  len = sqrt(len) * (x->det < 0 ? -1 : 1);
  if (len != 0 && isfinite(len))
    for (int rr = 0; rr < 3; rr++)
      o[rr] = (float)(t[rr] / len);
}

/* The primitive's vertices in world space, merged by position into the
 * output (unless keep_vertices); map[v] gets each one's output index. */
static gf_status add_vertices(reader *r, const char *where, const prim_data *p, const double m[16],
                              const prim_xform *x, uint32_t *map) {
  for (size_t v = 0; v < p->n; v++) {
    const double *q = p->pos + 3 * v;
    double w[3];
    for (int rr = 0; rr < 3; rr++)
      w[rr] = m[rr] * q[0] + m[4 + rr] * q[1] + m[8 + rr] * q[2] + m[12 + rr];
    if (!isfinite(w[0]) || !isfinite(w[1]) || !isfinite(w[2]))
      return gltf_fail(r, GF_ERR_FORMAT, "%s: vertex %zu is not finite after its node transform",
                       where, v);
    for (int rr = 0; rr < 3; rr++)
      w[rr] += 0.0; /* -0 becomes +0 */
    size_t s = hash_pos(w) & (r->hash_cap - 1);
    uint32_t found = UINT32_MAX;
    while (!r->keep_vertices && r->hash[s] != UINT32_MAX) {
      if (memcmp(r->pos + 3 * (size_t)r->hash[s], w, sizeof w) == 0) {
        found = r->hash[s];
        break;
      }
      s = (s + 1) & (r->hash_cap - 1);
    }
    double uvv[2] = {0, 0};
    if (p->uv) {
      double u0 = p->uv[2 * v], v0 = p->uv[2 * v + 1];
      uvv[0] = x->tu[0] * u0 + x->tu[2] * v0 + x->tu[4];
      uvv[1] = x->tu[1] * u0 + x->tu[3] * v0 + x->tu[5]; /* v down, as gf's own (formats/mesh.md) */
    }
    if (found != UINT32_MAX) {
      map[v] = found;
      if (r->uv && p->uv && (r->uv[2 * found] != uvv[0] || r->uv[2 * found + 1] != uvv[1]))
        r->uv_conflicts++;
      continue;
    }
    assert(r->nv < r->cap_v);
    size_t id = r->nv++;
    if (!r->keep_vertices)
      r->hash[s] = (uint32_t)id;
    map[v] = (uint32_t)id;
    memcpy(r->pos + 3 * id, w, sizeof w);
    if (r->uv) {
      r->uv[2 * id] = uvv[0];
      r->uv[2 * id + 1] = uvv[1];
    }
    if (r->nrm) {
      float *o = r->nrm + 3 * id;
      o[0] = o[1] = o[2] = 0;
      if (p->nrm)
        transform_normal(x, p->nrm + 3 * v, o);
    }
    if (r->col) {
      float *o = r->col + 3 * id;
      for (int rr = 0; rr < 3; rr++)
        o[rr] = p->col ? (float)p->col[(size_t)p->col_comp * v + (size_t)rr] : 1.0f;
    }
  }
  return GF_OK;
}

/* The primitive's triangles (list, strip or fan) through map; a mirroring
 * transform (flip) reverses the winding back. */
static void add_triangles(reader *r, const gf_gltf_primitive *pr, const prim_data *p,
                          const uint32_t *map, size_t tris, int flip) {
  for (size_t t = 0; t < tris; t++) {
    size_t c[3];
    if (pr->mode == 4) {
      c[0] = 3 * t, c[1] = 3 * t + 1, c[2] = 3 * t + 2;
    } else if (pr->mode == 5) {
      c[0] = t, c[1] = t + 1 + t % 2, c[2] = t + 2 - t % 2;
    } else {
      c[0] = t + 1, c[1] = t + 2, c[2] = 0;
    }
    uint32_t f[3];
    for (int k = 0; k < 3; k++) {
      size_t src = p->idx ? (size_t)p->idx[c[k]] : c[k];
      f[k] = map[src];
    }
    /* Strips and fans repeat a vertex to restart: those are not faces. */
    if (pr->mode != 4 && (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]))
      continue;
    if (flip) {
      uint32_t tmp = f[1];
      f[1] = f[2];
      f[2] = tmp;
    }
    assert(r->nf < r->cap_f);
    memcpy(r->faces + 3 * r->nf, f, sizeof f);
    r->nf++;
  }
}

static gf_status add_primitive(reader *r, size_t pi, const char *where, const double m[16],
                               size_t first_vertex) {
  const gf_gltf_primitive *pr = &r->doc->primitives[pi];
  prim_data p = {0};
  uint32_t *map = NULL;
  size_t tris = 0;
  prim_xform x;
  gf_status st;
  if ((st = prim_load(r, where, pr, &p)) || (st = prim_triangles(r, where, pr, &p, &tris)))
    goto done;
  prim_xform_of(r, pr, m, &x);
  map = malloc((p.n ? p.n : 1) * sizeof *map);
  if (!map || grow_vertices(r, r->nv + p.n) ||
      gf_array_grow((void **)&r->faces, &r->cap_f, r->nf + tris, 3 * sizeof(uint32_t))) {
    st = gltf_nomem(r);
    goto done;
  }
  if ((st = prepare_hash(r, first_vertex, p.n)) || (st = add_vertices(r, where, &p, m, &x, map)))
    goto done;
  add_triangles(r, pr, &p, map, tris, x.det < 0);
done:
  free(map);
  prim_free(&p);
  return st;
}

gf_status gltf_add_mesh(reader *r, long long mi, const double m[16]) {
  gf_gltf_doc *d = r->doc;
  if (mi < 0 || (size_t)mi >= d->mesh_count)
    return gltf_fail(r, GF_ERR_FORMAT, "meshes[%lld] does not exist (%zu meshes)", mi,
                     d->mesh_count);
  const gf_gltf_mesh *me = &d->meshes[mi];
  size_t first = r->nv;
  for (size_t k = 0; k < me->primitive_count; k++) {
    char where[64];
    snprintf(where, sizeof where, "meshes[%lld].primitives[%zu]", mi, k);
    gf_status st = add_primitive(r, me->first_primitive + k, where, m, first);
    if (st)
      return st;
  }
  return GF_OK;
}

/* Which attributes every primitive to be read has (only those are kept). */
void gltf_attributes_of(reader *r, long long mi, int *any, int *uv, int *nrm, int *col) {
  const gf_gltf_mesh *me = &r->doc->meshes[mi];
  for (size_t k = 0; k < me->primitive_count; k++) {
    const gf_gltf_primitive *p = &r->doc->primitives[me->first_primitive + k];
    int first = !*any;
    *any = 1;
    int hu = p->texcoord >= 0, hn = p->normal >= 0, hc = p->color >= 0;
    *uv = first ? hu : *uv && hu;
    *nrm = first ? hn : *nrm && hn;
    *col = first ? hc : *col && hc;
  }
}
