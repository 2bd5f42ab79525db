/* The gf_mesh container (gf/mesh.h): allocation, copies, bounds. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/mesh.h"

static void *alloc_array(size_t count, size_t elem) {
  /* calloc(0) may return NULL; a valid empty array is needed. */
  return calloc(count ? count : 1, elem);
}

gf_status gf_mesh_create(size_t vertex_count, size_t face_count, unsigned attributes, gf_mesh **out,
                         gf_error *err) {
  *out = NULL;
  if (vertex_count > GF_MESH_MAX_ELEMENTS || face_count > GF_MESH_MAX_ELEMENTS)
    return gf_error_set(err, GF_ERR_LIMIT,
                        "mesh of %zu vertices and %zu faces exceeds the limit of %zu elements",
                        vertex_count, face_count, (size_t)GF_MESH_MAX_ELEMENTS);
  gf_mesh *m = calloc(1, sizeof *m);
  if (!m)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  m->vertex_count = vertex_count;
  m->face_count = face_count;
  m->positions = alloc_array(vertex_count * 3, sizeof(double));
  m->faces = alloc_array(face_count * 3, sizeof(uint32_t));
  int ok = m->positions && m->faces;
  if (attributes & GF_MESH_UV)
    ok = ok && (m->uv = alloc_array(vertex_count * 2, sizeof(double)));
  if (attributes & GF_MESH_NORMAL)
    ok = ok && (m->normals = alloc_array(vertex_count * 3, sizeof(float)));
  if (attributes & GF_MESH_COLOR)
    ok = ok && (m->colors = alloc_array(vertex_count * 3, sizeof(float)));
  if (!ok) {
    gf_mesh_free(m);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a mesh of %zu vertices, %zu faces",
                        vertex_count, face_count);
  }
  *out = m;
  return GF_OK;
}

void gf_mesh_free(gf_mesh *m) {
  if (!m)
    return;
  free(m->positions);
  free(m->uv);
  free(m->normals);
  free(m->colors);
  free(m->faces);
  free(m);
}

gf_status gf_mesh_clone(const gf_mesh *src, gf_mesh **out, gf_error *err) {
  unsigned attr = (src->uv ? GF_MESH_UV : 0) | (src->normals ? GF_MESH_NORMAL : 0) |
                  (src->colors ? GF_MESH_COLOR : 0);
  gf_status s = gf_mesh_create(src->vertex_count, src->face_count, attr, out, err);
  if (s)
    return s;
  gf_mesh *m = *out;
  size_t nv = src->vertex_count;
  memcpy(m->positions, src->positions, nv * 3 * sizeof(double));
  memcpy(m->faces, src->faces, src->face_count * 3 * sizeof(uint32_t));
  if (src->uv)
    memcpy(m->uv, src->uv, nv * 2 * sizeof(double));
  if (src->normals)
    memcpy(m->normals, src->normals, nv * 3 * sizeof(float));
  if (src->colors)
    memcpy(m->colors, src->colors, nv * 3 * sizeof(float));
  m->uv_conflicts = src->uv_conflicts;
  return GF_OK;
}

/* Grows min/max by p when it is finite; returns whether it was. */
static int grow_finite(const double *p, double min[3], double max[3]) {
  if (!isfinite(p[0]) || !isfinite(p[1]) || !isfinite(p[2]))
    return 0;
  for (int k = 0; k < 3; k++) {
    if (p[k] < min[k])
      min[k] = p[k];
    if (p[k] > max[k])
      max[k] = p[k];
  }
  return 1;
}

int gf_mesh_bounds(const gf_mesh *m, double min[3], double max[3]) {
  for (int k = 0; k < 3; k++) {
    min[k] = DBL_MAX;
    max[k] = -DBL_MAX;
  }
  int any = 0;
  if (m->face_count) {
    for (size_t f = 0; f < 3 * m->face_count; f++) {
      uint32_t v = m->faces[f];
      if (v < m->vertex_count)
        any |= grow_finite(m->positions + 3 * (size_t)v, min, max);
    }
  } else {
    for (size_t v = 0; v < m->vertex_count; v++)
      any |= grow_finite(m->positions + 3 * v, min, max);
  }
  if (!any)
    for (int k = 0; k < 3; k++)
      min[k] = max[k] = 0;
  return any;
}
