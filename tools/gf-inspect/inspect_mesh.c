/* gf-inspect for meshes: counts, bounding box, topology, defects, uv. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/mesh.h"
#include "gf/param.h"
#include "inspect.h"
#include "png_write.h"

typedef struct uv_stats {
  size_t flipped, zero_area, outside;
  double min[2], max[2];
  gf_param_quality q;
} uv_stats;

/* Orientation of each uv triangle with gf-param's exact predicate, and the
 * distortion of the map: the same numbers gf-param reports. */
static int measure_uv(const gf_mesh *m, uv_stats *s, gf_error *err) {
  memset(s, 0, sizeof *s);
  if (gf_param_measure(m, &s->q, err) != GF_OK) return 0;
  s->flipped = s->q.flipped_triangles;
  s->zero_area = s->q.degenerate_triangles;
  memcpy(s->min, s->q.uv_min, sizeof s->min);
  memcpy(s->max, s->q.uv_max, sizeof s->max);
  for (size_t v = 0; v < m->vertex_count; v++) {
    const double *t = m->uv + 2 * v;
    if (!(t[0] >= 0 && t[0] <= 1 && t[1] >= 0 && t[1] <= 1)) s->outside++;
  }
  return 1;
}

static void json_defects(tool_json *j, const gf_mesh_defects *d) {
  json_key(j, "defects");
  json_object_begin(j);
  json_key(j, "nonfinite_vertices"), json_uint(j, d->nonfinite_vertices);
  json_key(j, "nonfinite_attributes"), json_uint(j, d->nonfinite_attributes);
  json_key(j, "out_of_range_indices"), json_uint(j, d->out_of_range_indices);
  json_key(j, "repeated_index_faces"), json_uint(j, d->repeated_index_faces);
  json_key(j, "zero_area_faces"), json_uint(j, d->zero_area_faces);
  json_key(j, "duplicate_faces"), json_uint(j, d->duplicate_faces);
  json_key(j, "unreferenced_vertices"), json_uint(j, d->unreferenced_vertices);
  json_key(j, "duplicate_vertices"), json_uint(j, d->duplicate_vertices);
  json_key(j, "nonmanifold_edges"), json_uint(j, d->nonmanifold_edges);
  json_key(j, "nonmanifold_vertices"), json_uint(j, d->nonmanifold_vertices);
  json_key(j, "inconsistent_edges"), json_uint(j, d->inconsistent_edges);
  json_object_end(j);
}

/* "a,b" as a JSON array of strings. */
static void json_names(tool_json *j, const char *list) {
  json_array_begin(j);
  char buf[512];
  snprintf(buf, sizeof buf, "%s", list);
  for (char *s = buf; *s;) {
    char *e = strchr(s, ',');
    if (e) *e = 0;
    json_string(j, s);
    if (!e) break;
    s = e + 1;
  }
  json_array_end(j);
}

static void print_json(const char *path, const gf_mesh *m, const char *format,
                       const gf_topology *t, const gf_mesh_defects *d, const double lo[3],
                       const double hi[3], const uv_stats *uv, const gf_gltf_summary *g) {
  tool_json j;
  json_begin(&j, stdout, 0);
  json_object_begin(&j);
  json_key(&j, "file"), json_string(&j, path);
  json_key(&j, "kind"), json_string(&j, "mesh");
  json_key(&j, "format"), json_string(&j, format);
  json_key(&j, "vertices"), json_uint(&j, t->vertices);
  json_key(&j, "vertex_records"), json_uint(&j, m->vertex_count);
  json_key(&j, "faces"), json_uint(&j, m->face_count);
  json_key(&j, "edges"), json_uint(&j, t->edges);
  json_key(&j, "components"), json_uint(&j, t->component_count);
  json_key(&j, "boundary_loops"), json_uint(&j, t->boundary_loops);
  json_key(&j, "boundary_edges"), json_uint(&j, t->boundary_edges);
  json_key(&j, "euler"), json_int(&j, t->euler);
  json_key(&j, "genus");
  if (t->genus >= 0)
    json_int(&j, t->genus);
  else
    json_null(&j);
  json_key(&j, "manifold"), json_bool(&j, t->manifold);
  json_key(&j, "oriented"), json_bool(&j, t->oriented);
  json_key(&j, "degenerate_faces"), json_uint(&j, d->zero_area_faces);
  json_key(&j, "bbox_min"), json_doubles(&j, lo, 3);
  json_key(&j, "bbox_max"), json_doubles(&j, hi, 3);
  json_key(&j, "has_uv"), json_bool(&j, m->uv != NULL);
  json_key(&j, "has_normals"), json_bool(&j, m->normals != NULL);
  json_key(&j, "has_colors"), json_bool(&j, m->colors != NULL);
  if (m->uv) {
    json_key(&j, "flipped_triangles"), json_uint(&j, uv->flipped);
    json_key(&j, "zero_area_uv_triangles"), json_uint(&j, uv->zero_area);
    json_key(&j, "uv_outside_unit_square"), json_uint(&j, uv->outside);
    json_key(&j, "uv_min"), json_doubles(&j, uv->min, 2);
    json_key(&j, "uv_max"), json_doubles(&j, uv->max, 2);
    json_key(&j, "uv_conflicts"), json_uint(&j, m->uv_conflicts);
    json_key(&j, "qc_mean"), json_double(&j, uv->q.qc_mean);
    json_key(&j, "qc_max"), json_double(&j, uv->q.qc_max);
    json_key(&j, "area_distortion_mean"), json_double(&j, uv->q.area_mean);
    json_key(&j, "stretch_l2"), json_double(&j, uv->q.stretch_l2);
  }
  json_defects(&j, d);
  if (g) {
    json_key(&j, "gltf");
    json_object_begin(&j);
    json_key(&j, "container"), json_string(&j, g->binary ? "glb" : "gltf");
    json_key(&j, "meshes"), json_uint(&j, g->meshes);
    json_key(&j, "primitives"), json_uint(&j, g->primitives);
    json_key(&j, "nodes"), json_uint(&j, g->nodes);
    json_key(&j, "scenes"), json_uint(&j, g->scenes);
    json_key(&j, "instances"), json_uint(&j, g->instances);
    json_key(&j, "materials"), json_uint(&j, g->materials);
    json_key(&j, "images"), json_uint(&j, g->images);
    json_key(&j, "accessors"), json_uint(&j, g->accessors);
    json_key(&j, "buffer_views"), json_uint(&j, g->buffer_views);
    json_key(&j, "buffers"), json_uint(&j, g->buffers);
    json_key(&j, "draco_primitives"), json_uint(&j, g->draco_primitives);
    json_key(&j, "meshopt_views"), json_uint(&j, g->meshopt_views);
    json_key(&j, "extensions_used"), json_names(&j, g->extensions_used);
    json_key(&j, "extensions_required"), json_names(&j, g->extensions_required);
    json_object_end(&j);
  }
  json_key(&j, "component_list");
  json_array_begin(&j);
  for (size_t c = 0; c < t->component_count; c++) {
    const gf_component *k = &t->components[c];
    json_object_begin(&j);
    json_key(&j, "faces"), json_uint(&j, k->faces);
    json_key(&j, "vertices"), json_uint(&j, k->vertices);
    json_key(&j, "edges"), json_uint(&j, k->edges);
    json_key(&j, "boundary_loops"), json_uint(&j, k->boundary_loops);
    json_key(&j, "euler"), json_int(&j, k->euler);
    json_key(&j, "genus");
    if (k->genus >= 0)
      json_int(&j, k->genus);
    else
      json_null(&j);
    json_key(&j, "manifold"), json_bool(&j, k->manifold);
    json_key(&j, "area"), json_double(&j, k->area);
    json_object_end(&j);
  }
  json_array_end(&j);
  json_object_end(&j);
  json_end(&j);
}

static void print_defect(const char *what, size_t n) {
  if (n) fprintf(INSPECT_OUT, "  %-28s %zu\n", what, n);
}

static void print_human(const char *path, const gf_mesh *m, const char *format,
                        const gf_topology *t, const gf_mesh_defects *d, const double lo[3],
                        const double hi[3], const uv_stats *uv, const gf_gltf_summary *g) {
  fprintf(INSPECT_OUT, "%s: %s mesh\n", path, format);
  if (g) {
    fprintf(INSPECT_OUT, "  glTF          %s: %zu meshes, %zu primitives, %zu nodes, %zu scenes; %zu mesh "
           "instances read\n", g->binary ? "glb" : "gltf", g->meshes, g->primitives, g->nodes,
           g->scenes, g->instances);
    if (g->draco_primitives || g->meshopt_views)
      fprintf(INSPECT_OUT, "  compressed    %zu Draco primitives, %zu meshopt buffer views\n",
             g->draco_primitives, g->meshopt_views);
    fprintf(INSPECT_OUT, "  extensions    %s\n", g->extensions_used[0] ? g->extensions_used : "none");
  }
  fprintf(INSPECT_OUT, "  vertices      %zu", t->vertices);
  if (m->vertex_count != t->vertices) fprintf(INSPECT_OUT, " (%zu stored)", m->vertex_count);
  fprintf(INSPECT_OUT, "\n  faces         %zu\n  edges         %zu\n", m->face_count, t->edges);
  fprintf(INSPECT_OUT, "  components    %zu\n  boundary loops %zu\n  euler         %ld\n", t->component_count,
         t->boundary_loops, t->euler);
  if (t->genus >= 0)
    fprintf(INSPECT_OUT, "  genus         %ld\n", t->genus);
  else
    fprintf(INSPECT_OUT, "  genus         undefined (not a manifold)\n");
  fprintf(INSPECT_OUT, "  manifold      %s, %s\n", t->manifold ? "yes" : "no",
         t->oriented ? "consistently oriented" : "inconsistently oriented");
  fprintf(INSPECT_OUT, "  bbox          [%.9g %.9g %.9g] .. [%.9g %.9g %.9g]\n", lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  fprintf(INSPECT_OUT, "  attributes   %s%s%s%s\n", m->uv ? " uv" : "", m->normals ? " normals" : "",
         m->colors ? " colors" : "", (m->uv || m->normals || m->colors) ? "" : " none");
  if (m->uv)
    fprintf(INSPECT_OUT, "  uv            [%.6g %.6g] .. [%.6g %.6g], %zu flipped, %zu zero-area, %zu outside [0,1]^2\n",
           uv->min[0], uv->min[1], uv->max[0], uv->max[1], uv->flipped, uv->zero_area, uv->outside);
  size_t total = d->nonfinite_vertices + d->nonfinite_attributes + d->out_of_range_indices +
                 d->zero_area_faces + d->duplicate_faces + d->unreferenced_vertices +
                 d->duplicate_vertices + d->nonmanifold_edges + d->nonmanifold_vertices +
                 d->inconsistent_edges;
  if (!total) {
    fprintf(INSPECT_OUT, "  defects       none\n");
    return;
  }
  fprintf(INSPECT_OUT, "  defects:\n");
  print_defect("non-finite vertices", d->nonfinite_vertices);
  print_defect("non-finite attributes", d->nonfinite_attributes);
  print_defect("indices out of range", d->out_of_range_indices);
  print_defect("faces repeating a vertex", d->repeated_index_faces);
  print_defect("zero-area faces", d->zero_area_faces);
  print_defect("duplicate faces", d->duplicate_faces);
  print_defect("unreferenced vertices", d->unreferenced_vertices);
  print_defect("duplicate vertices", d->duplicate_vertices);
  print_defect("non-manifold edges", d->nonmanifold_edges);
  print_defect("non-manifold vertices", d->nonmanifold_vertices);
  print_defect("inconsistently wound edges", d->inconsistent_edges);
  if (t->component_count > 1) {
    fprintf(INSPECT_OUT, "  largest components (faces):");
    for (size_t c = 0; c < t->component_count && c < 8; c++) fprintf(INSPECT_OUT, " %zu", t->components[c].faces);
    fprintf(INSPECT_OUT, "%s\n", t->component_count > 8 ? " ..." : "");
  }
}

/* ---- --png: the uv layout -------------------------------------------------- */

#define UV_SIDE 512

static int cmp_u64(const void *a, const void *b) {
  uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
  return x < y ? -1 : x > y;
}

static void uv_pixel(const gf_mesh *m, uint32_t v, double p[2]) {
  p[0] = m->uv[2 * (size_t)v] * (UV_SIDE - 1);
  p[1] = m->uv[2 * (size_t)v + 1] * (UV_SIDE - 1); /* v grows down, as pixels do */
}

static void plot_line(uint8_t *rgb, const double a[2], const double b[2], const uint8_t c[3]) {
  double dx = b[0] - a[0], dy = b[1] - a[1];
  int steps = (int)(fabs(dx) > fabs(dy) ? fabs(dx) : fabs(dy)) + 1;
  if (steps > 4 * UV_SIDE)
    steps = 4 * UV_SIDE;
  for (int k = 0; k <= steps; k++) {
    double t = (double)k / steps;
    long x = lround(a[0] + t * dx), y = lround(a[1] + t * dy);
    if (x >= 0 && y >= 0 && x < UV_SIDE && y < UV_SIDE)
      memcpy(rgb + 3 * ((size_t)y * UV_SIDE + (size_t)x), c, 3);
  }
}

/* The uv layout on the unit square, UV_SIDE pixels a side (u right, v
 * down): faces light grey (flipped ones orange), their edges grey, the edges
 * of one face only (the cut's seams and the mesh's border) red. */
static int write_uv_png(const char *name, const gf_mesh *m, const char *out) {
  if (!m->uv) {
    tool_error("%s: --png pictures a mesh's uv layout, and this mesh has no uv", name);
    return TOOL_EXIT_FAILURE;
  }
  size_t nedges = 3 * m->face_count;
  uint8_t *rgb = malloc((size_t)UV_SIDE * UV_SIDE * 3);
  uint64_t *edges = malloc((nedges ? nedges : 1) * sizeof *edges);
  if (!rgb || !edges) {
    free(rgb), free(edges);
    tool_error("%s: out of memory for the uv picture", name);
    return TOOL_EXIT_FAILURE;
  }
  memset(rgb, 24, (size_t)UV_SIDE * UV_SIDE * 3);
  static const uint8_t face_c[3] = {200, 200, 200}, flip_c[3] = {255, 140, 0},
                       edge_c[3] = {120, 120, 120}, seam_c[3] = {230, 20, 20};
  for (size_t f = 0; f < m->face_count; f++) {
    const uint32_t *t = m->faces + 3 * f;
    double p[3][2];
    for (int k = 0; k < 3; k++)
      uv_pixel(m, t[k], p[k]);
    double area = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1]) - (p[1][1] - p[0][1]) * (p[2][0] - p[0][0]);
    const uint8_t *c = area > 0 ? face_c : flip_c;
    double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};
    for (int k = 0; k < 3; k++)
      for (int a = 0; a < 2; a++)
        lo[a] = fmin(lo[a], p[k][a]), hi[a] = fmax(hi[a], p[k][a]);
    if (!(lo[0] >= -1 && lo[1] >= -1 && hi[0] <= UV_SIDE && hi[1] <= UV_SIDE))
      continue; /* outside the square (gf-inspect counts those) */
    for (long y = (long)ceil(lo[1]); y <= (long)floor(hi[1]); y++)
      for (long x = (long)ceil(lo[0]); x <= (long)floor(hi[0]); x++) {
        double w[3];
        for (int k = 0; k < 3; k++) {
          const double *a = p[(k + 1) % 3], *b = p[(k + 2) % 3];
          w[k] = (b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]);
        }
        int in = (w[0] >= 0 && w[1] >= 0 && w[2] >= 0) || (w[0] <= 0 && w[1] <= 0 && w[2] <= 0);
        if (in && x >= 0 && y >= 0 && x < UV_SIDE && y < UV_SIDE)
          memcpy(rgb + 3 * ((size_t)y * UV_SIDE + (size_t)x), c, 3);
      }
    for (int k = 0; k < 3; k++) {
      uint32_t a = t[k], b = t[(k + 1) % 3];
      edges[3 * f + (size_t)k] = a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a;
    }
  }
  qsort(edges, nedges, sizeof *edges, cmp_u64);
  for (size_t i = 0; i < nedges;) {
    size_t j = i;
    while (j < nedges && edges[j] == edges[i])
      j++;
    double a[2], b[2];
    uv_pixel(m, (uint32_t)(edges[i] >> 32), a);
    uv_pixel(m, (uint32_t)(edges[i] & 0xffffffffu), b);
    plot_line(rgb, a, b, j - i == 1 ? seam_c : edge_c);
    i = j;
  }
  /* The seams again, on top of the edges they share pixels with. */
  for (size_t i = 0; i < nedges;) {
    size_t j = i;
    while (j < nedges && edges[j] == edges[i])
      j++;
    if (j - i == 1) {
      double a[2], b[2];
      uv_pixel(m, (uint32_t)(edges[i] >> 32), a);
      uv_pixel(m, (uint32_t)(edges[i] & 0xffffffffu), b);
      plot_line(rgb, a, b, seam_c);
    }
    i = j;
  }
  free(edges);
  gf_error err = {0};
  gf_status st = tool_png_write_comment(out, UV_SIDE, UV_SIDE, 3, rgb, 3 * UV_SIDE,
                                        "uv layout: faces grey (flipped orange), seams and border red",
                                        &err);
  free(rgb);
  return st ? tool_fail(&err) : TOOL_EXIT_OK;
}

int inspect_mesh(const char *path, const void *data, size_t size, const inspect_options *o) {
  gf_error err = {0};
  gf_mesh_read_options ro = {0};
  ro.format = (gf_mesh_format)o->mesh_format;
  ro.mesh = o->mesh;
  const char *name = tool_input_name(path);
  if (ro.format == GF_MESH_FORMAT_AUTO) ro.format = gf_mesh_format_sniff(data, size);
  gf_mesh *m = NULL;
  /* A .gltf's external buffers resolve in its own folder: read it by path. */
  gf_status rs = ro.format == GF_MESH_FORMAT_GLTF && strcmp(path, "-") != 0
                     ? gf_mesh_read(path, &ro, &m, &err)
                     : gf_mesh_read_memory(data, size, name, &ro, &m, &err);
  if (rs != GF_OK) return tool_fail(&err);
  gf_mesh_defects d;
  gf_topology *t = NULL;
  if (gf_mesh_validate(m, &d, &err) != GF_OK || gf_mesh_topology(m, &t, &err) != GF_OK) {
    gf_mesh_free(m);
    return tool_fail(&err);
  }
  double lo[3], hi[3];
  gf_mesh_bounds(m, lo, hi);
  uv_stats uv;
  memset(&uv, 0, sizeof uv);
  if (m->uv && !measure_uv(m, &uv, &err)) {
    gf_topology_free(t);
    gf_mesh_free(m);
    return tool_fail(&err);
  }
  const char *format = gf_mesh_format_name(ro.format);
  gf_gltf_summary gs, *g = NULL;
  if (ro.format == GF_MESH_FORMAT_GLTF && gf_mesh_gltf_summary(data, size, name, &gs, &err) == GF_OK)
    g = &gs;
  if (o->json)
    print_json(path, m, format, t, &d, lo, hi, &uv, g);
  else if (!o->args->quiet)
    print_human(name, m, format, t, &d, lo, hi, &uv, g);
  int rc = o->png ? write_uv_png(name, m, o->png) : TOOL_EXIT_OK;
  gf_topology_free(t);
  gf_mesh_free(m);
  return rc;
}
