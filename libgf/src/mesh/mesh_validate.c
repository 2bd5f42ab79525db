/* Defect counts (gf/mesh.h): the checks each stage runs before it trusts a
 * mesh, and the message that names what it refuses. Connectivity defects
 * come from gf_mesh_topology; the geometric ones are counted here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "common/util.h"
#include "gf/mesh.h"

static int finite3(const double *p) {
  return isfinite(p[0]) && isfinite(p[1]) && isfinite(p[2]);
}

typedef struct tri_key {
  uint32_t v[3];
} tri_key;

static int cmp_tri(const void *a, const void *b) {
  const tri_key *x = a, *y = b;
  for (int k = 0; k < 3; k++)
    if (x->v[k] != y->v[k])
      return x->v[k] < y->v[k] ? -1 : 1;
  return 0;
}

/* A referenced vertex with its position, sorted by the position's bytes: a
 * record rather than an index into the mesh, so that the comparison needs no
 * context (qsort has no argument for one) and validation stays reentrant. */
typedef struct pos_key {
  double p[3];
  uint32_t v;
} pos_key;

static int cmp_pos(const void *a, const void *b) {
  const pos_key *x = a, *y = b;
  int c = memcmp(x->p, y->p, sizeof x->p);
  if (c)
    return c;
  return x->v < y->v ? -1 : x->v > y->v;
}

gf_status gf_mesh_validate(const gf_mesh *m, gf_mesh_defects *d, gf_error *err) {
  memset(d, 0, sizeof *d);
  size_t nv = m->vertex_count, nf = m->face_count;
  for (size_t v = 0; v < nv; v++) {
    if (!finite3(m->positions + 3 * v))
      d->nonfinite_vertices++;
    int bad = 0;
    if (m->uv)
      bad |= !isfinite(m->uv[2 * v]) || !isfinite(m->uv[2 * v + 1]);
    for (int k = 0; k < 3; k++) {
      if (m->normals)
        bad |= !isfinite(m->normals[3 * v + (size_t)k]);
      if (m->colors)
        bad |= !isfinite(m->colors[3 * v + (size_t)k]);
    }
    d->nonfinite_attributes += (size_t)bad;
  }
  gf_status status = GF_OK;
  unsigned char *used = calloc(nv + 1, 1);
  tri_key *keys = malloc((nf + 1) * sizeof *keys);
  pos_key *ids = malloc((nv + 1) * sizeof *ids);
  if (!used || !keys || !ids) {
    status = gf_error_set(err, GF_ERR_NOMEM, "out of memory validating the mesh");
    goto done;
  }
  double lo[3], hi[3];
  gf_mesh_bounds(m, lo, hi);
  double diag2 = 0;
  for (int k = 0; k < 3; k++)
    diag2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
  double zero_area = 1e-12 * diag2;
  size_t nk = 0;
  for (size_t f = 0; f < nf; f++) {
    const uint32_t *t = m->faces + 3 * f;
    int out = 0;
    for (int k = 0; k < 3; k++)
      if (t[k] >= nv) {
        d->out_of_range_indices++;
        out = 1;
      }
    if (out)
      continue;
    used[t[0]] = used[t[1]] = used[t[2]] = 1;
    int repeated = t[0] == t[1] || t[1] == t[2] || t[2] == t[0];
    if (repeated) {
      d->repeated_index_faces++;
      d->zero_area_faces++;
    } else {
      double area = gf_tri_area(m->positions + 3 * (size_t)t[0], m->positions + 3 * (size_t)t[1],
                                m->positions + 3 * (size_t)t[2]);
      /* NaN compares false: a face on a non-finite vertex is not counted
       * here, it is already counted as a non-finite vertex. */
      if (area <= zero_area)
        d->zero_area_faces++;
    }
    tri_key key = {{t[0], t[1], t[2]}};
    /* Sort the three indices so that any rotation or flip matches. */
    for (int i = 0; i < 2; i++)
      for (int j = 0; j < 2 - i; j++)
        if (key.v[j] > key.v[j + 1]) {
          uint32_t s = key.v[j];
          key.v[j] = key.v[j + 1];
          key.v[j + 1] = s;
        }
    keys[nk++] = key;
  }
  qsort(keys, nk, sizeof *keys, cmp_tri);
  for (size_t i = 1; i < nk; i++)
    if (cmp_tri(&keys[i], &keys[i - 1]) == 0)
      d->duplicate_faces++;

  size_t ni = 0;
  for (size_t v = 0; v < nv; v++) {
    if (!used[v]) {
      d->unreferenced_vertices++;
      continue;
    }
    memcpy(ids[ni].p, m->positions + 3 * v, sizeof ids[ni].p);
    ids[ni++].v = (uint32_t)v;
  }
  qsort(ids, ni, sizeof *ids, cmp_pos);
  for (size_t i = 1; i < ni; i++)
    if (memcmp(ids[i].p, ids[i - 1].p, sizeof ids[i].p) == 0)
      d->duplicate_vertices++;

  gf_topology *topo = NULL;
  if ((status = gf_mesh_topology(m, &topo, err)))
    goto done;
  d->nonmanifold_edges = topo->nonmanifold_edges;
  d->nonmanifold_vertices = topo->nonmanifold_vertices;
  d->inconsistent_edges = topo->inconsistent_edges;
  gf_topology_free(topo);
done:
  free(used);
  free(keys);
  free(ids);
  return status;
}

static void append(char *buf, size_t cap, size_t *len, size_t count, const char *what) {
  if (!count || *len >= cap)
    return;
  int n = snprintf(buf + *len, cap - *len, "%s%zu %s", *len ? ", " : "", count, what);
  if (n > 0)
    *len += (size_t)n;
}

gf_status gf_mesh_require(const gf_mesh *m, unsigned req, const char *name, gf_error *err) {
  if (!name)
    name = "mesh";
  if ((req & GF_REQUIRE_UV) && !m->uv)
    return gf_error_set(err, GF_ERR_INVALID, "%s: the mesh has no uv coordinates", name);
  if (m->face_count == 0)
    return gf_error_set(err, GF_ERR_INVALID, "%s: the mesh has no faces", name);
  gf_mesh_defects d;
  gf_status s = gf_mesh_validate(m, &d, err);
  if (s)
    return s;
  char buf[600];
  size_t len = 0;
  if (req & GF_REQUIRE_FINITE) {
    append(buf, sizeof buf, &len, d.nonfinite_vertices,
           "vertices with NaN or infinite coordinates");
    append(buf, sizeof buf, &len, d.nonfinite_attributes,
           "vertices with NaN or infinite uv, normal or color");
  }
  if (req & GF_REQUIRE_VALID_INDICES)
    append(buf, sizeof buf, &len, d.out_of_range_indices, "face indices out of range");
  if (req & GF_REQUIRE_NO_REPEATED_INDEX)
    append(buf, sizeof buf, &len, d.repeated_index_faces, "faces that repeat a vertex");
  if (req & GF_REQUIRE_NO_ZERO_AREA)
    append(buf, sizeof buf, &len, d.zero_area_faces - d.repeated_index_faces, "zero-area faces");
  if (req & GF_REQUIRE_NO_DUPLICATE_FACES)
    append(buf, sizeof buf, &len, d.duplicate_faces, "duplicate faces");
  if (req & GF_REQUIRE_MANIFOLD) {
    append(buf, sizeof buf, &len, d.nonmanifold_edges, "non-manifold edges");
    append(buf, sizeof buf, &len, d.nonmanifold_vertices, "non-manifold vertices");
  }
  if (req & GF_REQUIRE_ORIENTED)
    append(buf, sizeof buf, &len, d.inconsistent_edges, "edges with inconsistent face winding");
  if (len)
    return gf_error_set(err, GF_ERR_INVALID, "%s: %s", name, buf);
  return GF_OK;
}
