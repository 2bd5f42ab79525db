/* The glTF summary gf-inspect prints (gf/mesh.h). */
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

/* ---- The summary (gf-inspect) ----------------------------------------- */

static void join(char *dst, size_t cap, char *const *names, size_t n) {
  size_t w = 0;
  dst[0] = 0;
  for (size_t i = 0; i < n; i++) {
    size_t l = strlen(names[i]);
    if (w + l + 5 >= cap) {
      snprintf(dst + w, cap - w, "%s...", w ? "," : "");
      return;
    }
    w += (size_t)snprintf(dst + w, cap - w, "%s%s", w ? "," : "", names[i]);
  }
}

gf_status gf_mesh_gltf_summary(const void *data, size_t size, const char *name,
                               gf_gltf_summary *out, gf_error *err) {
  memset(out, 0, sizeof *out);
  reader r = {0};
  r.name = name ? name : "glTF";
  r.err = err;
  r.max_elements = GF_MESH_MAX_ELEMENTS;
  r.max_bytes = (size_t)4 << 30;
  r.input_size = size;
  if (!data)
    return gf_error_set(err, GF_ERR_ARGUMENT, "%s: no data", r.name);
  gf_status st = gltf_parse(&r, data, size, 0);
  instance *in = NULL;
  size_t ni = 0;
  if (!st)
    st = gltf_collect(&r, &in, &ni);
  if (!st) {
    gf_gltf_doc *d = r.doc;
    out->meshes = d->mesh_count;
    out->primitives = d->primitive_count;
    out->nodes = d->node_count;
    out->scenes = d->scene_count;
    out->materials = d->material_count;
    out->images = r.image_count;
    out->accessors = d->accessor_count;
    out->buffer_views = d->view_count;
    out->buffers = d->buffer_count;
    out->instances = ni;
    out->binary = r.is_glb;
    for (size_t i = 0; i < d->primitive_count; i++)
      out->draco_primitives += d->primitives[i].has_draco ? 1 : 0;
    for (size_t i = 0; i < d->view_count; i++)
      out->meshopt_views += d->views[i].has_meshopt ? 1 : 0;
    join(out->extensions_used, sizeof out->extensions_used, d->extensions_used,
         d->extensions_used_count);
    join(out->extensions_required, sizeof out->extensions_required, d->extensions_required,
         d->extensions_required_count);
  }
  free(in);
  gltf_reader_free(&r);
  return st;
}
