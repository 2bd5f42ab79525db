/* Defect counts (gf/mesh.h): the checks each stage runs before it trusts a
 * mesh, and the message that names what it refuses. Connectivity defects
 * come from gf_mesh_topology; the geometric ones are counted here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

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

static const double *sort_positions; /* qsort has no context argument */

static int cmp_pos(const void *a, const void *b) {
  uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
  int c =
      memcmp(sort_positions + 3 * (size_t)x, sort_positions + 3 * (size_t)y, 3 * sizeof(double));
  if (c)
    return c;
  return x < y ? -1 : x > y;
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
  unsigned char *used = calloc(nv + 1, 1);
  tri_key *keys = malloc((nf + 1) * sizeof *keys);
  if (!used || !keys) {
    free(used), free(keys);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory validating the mesh");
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
      const double *a = m->positions + 3 * (size_t)t[0], *b = m->positions + 3 * (size_t)t[1],
                   *c = m->positions + 3 * (size_t)t[2];
      double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      double w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      double x = u[1] * w[2] - u[2] * w[1], y = u[2] * w[0] - u[0] * w[2],
             z = u[0] * w[1] - u[1] * w[0];
      double area = 0.5 * sqrt(x * x + y * y + z * z);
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
  free(keys);

  uint32_t *ids = malloc((nv + 1) * sizeof *ids);
  if (!ids) {
    free(used);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory validating the mesh");
  }
  size_t ni = 0;
  for (size_t v = 0; v < nv; v++) {
    if (!used[v])
      d->unreferenced_vertices++;
    else
      ids[ni++] = (uint32_t)v;
  }
  free(used);
  sort_positions = m->positions;
  qsort(ids, ni, sizeof *ids, cmp_pos);
  for (size_t i = 1; i < ni; i++)
    if (memcmp(m->positions + 3 * (size_t)ids[i], m->positions + 3 * (size_t)ids[i - 1],
               3 * sizeof(double)) == 0)
      d->duplicate_vertices++;
  free(ids);

  gf_topology *topo = NULL;
  gf_status s = gf_mesh_topology(m, &topo, err);
  if (s)
    return s;
  d->nonmanifold_edges = topo->nonmanifold_edges;
  d->nonmanifold_vertices = topo->nonmanifold_vertices;
  d->inconsistent_edges = topo->inconsistent_edges;
  gf_topology_free(topo);
  return GF_OK;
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
