/* glTF 2.0 input (.gltf and .glb): the checks between an untrusted file and
 * the mesh (formats/mesh.md, section "glTF 2.0").
 *
 * The steps, each one function:
 *   1. glb_split      the GLB container: header, JSON chunk, BIN chunk;
 *   2. json_buffers   a strict scan of the JSON that finds every buffer's
 *                     "uri" and "byteLength" and rewrites them so that
 *                     tinygltf (mesh_io_gltf.cpp) parses the structure but
 *                     never reads a byte of data;
 *   3. load_buffers   each buffer's bytes: the BIN chunk, a data: URI, or a
 *                     relative file inside the .gltf's own folder (absolute
 *                     paths, "..", symbolic links out of it and URI schemes
 *                     are refused);
 *   4. check_views    every buffer view and EXT_meshopt_compression source
 *                     against its buffer;
 *   5. read_accessor  an accessor's offset, stride, count and type against
 *                     its view (and its sparse substitution), then every
 *                     element as binary64, non-finite values refused;
 *   6. add_primitive  a primitive's attributes, indices and mode as
 *                     triangles, transformed by its node's world matrix and
 *                     merged by position into the output mesh.
 * Every message is "FILE: JSON-PATH: problem", e.g. "a.gltf: accessors[3]:
 * ...".
 */
#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gf/io.h"
#include "gf/mesh.h"
#include "mesh_read_gltf.h"

/* ---- Sniffing --------------------------------------------------------- */

int mesh_gltf_sniff(const void *data, size_t size) {
  const unsigned char *d = data;
  if (size >= 12 && memcmp(d, "glTF", 4) == 0)
    return 1;
  size_t i = 0;
  if (size >= 3 && d[0] == 0xEF && d[1] == 0xBB && d[2] == 0xBF)
    i = 3;
  while (i < size && (d[i] == ' ' || d[i] == '\t' || d[i] == '\r' || d[i] == '\n'))
    i++;
  if (i >= size || d[i] != '{')
    return 0;
  size_t limit = size < 65536 ? size : 65536;
  for (size_t k = i; k + 7 <= limit; k++)
    if (memcmp(d + k, "\"asset\"", 7) == 0)
      return 1;
  return 0;
}

gf_status gltf_fail(reader *r, gf_status st, const char *fmt, ...) {
  char msg[768];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(msg, sizeof msg, fmt, ap);
  va_end(ap);
  return gf_error_set(r->err, st, "%s: %s", r->name, msg);
}

gf_status gltf_nomem(reader *r) {
  return gltf_fail(r, GF_ERR_NOMEM, "out of memory");
}

gf_status gltf_collect(reader *r, instance **out, size_t *count) {
  gf_gltf_doc *d = r->doc;
  *out = NULL;
  *count = 0;
  static const double I[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (d->node_count == 0 && d->scene_count == 0) { /* meshes only: each once */
    instance *in = calloc(d->mesh_count ? d->mesh_count : 1, sizeof *in);
    if (!in)
      return gltf_nomem(r);
    for (size_t i = 0; i < d->mesh_count; i++) {
      in[i].mesh = (long long)i;
      memcpy(in[i].m, I, sizeof I);
    }
    *out = in;
    *count = d->mesh_count;
    return GF_OK;
  }
  unsigned char *seen = calloc(d->node_count ? d->node_count : 1, 1), *child = NULL;
  long long *roots = NULL;
  size_t root_count = 0;
  if (!seen)
    return gltf_nomem(r);
  long long scene = d->default_scene >= 0 ? d->default_scene : d->scene_count ? 0 : -1;
  if (scene >= (long long)d->scene_count) {
    free(seen);
    return gltf_fail(r, GF_ERR_FORMAT, "scene: %lld names no scene (%zu)", scene, d->scene_count);
  }
  if (scene >= 0) {
    roots = d->scene_nodes + d->scenes[scene].first_node;
    root_count = d->scenes[scene].node_count;
  }
  /* The stack holds node indices with their parents' matrices. */
  size_t cap = d->node_count + 1, sp = 0, ni = 0, icap = 0;
  long long *stack = malloc(cap * sizeof *stack);
  double *mats = malloc(cap * 16 * sizeof *mats);
  instance *in = NULL;
  gf_status st = GF_OK;
  if (!stack || !mats) {
    st = gltf_nomem(r);
    goto out;
  }
  /* Without a scene, every node that is nobody's child is a root. */
  if (scene < 0) {
    child = calloc(d->node_count, 1);
    if (!child) {
      st = gltf_nomem(r);
      goto out;
    }
    for (size_t i = 0; i < d->children_count; i++)
      if (d->children[i] >= 0 && (size_t)d->children[i] < d->node_count)
        child[d->children[i]] = 1;
  }
  size_t rcount = scene >= 0 ? root_count : d->node_count;
  for (size_t ri = rcount; ri-- > 0;) {
    long long n = scene >= 0 ? roots[ri] : (long long)ri;
    if (scene < 0 && child[n])
      continue;
    if (n < 0 || (size_t)n >= d->node_count) {
      st = gltf_fail(r, GF_ERR_FORMAT, "scenes[%lld].nodes[%zu]: %lld names no node (%zu)", scene,
                     ri, n, d->node_count);
      goto out;
    }
    if (sp >= cap) {
      st = gltf_fail(r, GF_ERR_FORMAT, "nodes[%lld]: reached twice from the scene", n);
      goto out;
    }
    stack[sp] = n;
    memcpy(mats + 16 * sp, I, sizeof I);
    sp++;
  }
  while (sp > 0) {
    sp--;
    long long n = stack[sp];
    double m[16];
    if (seen[n]) {
      st = gltf_fail(r, GF_ERR_FORMAT, "nodes[%lld]: reached twice (a cycle, or two parents)", n);
      goto out;
    }
    seen[n] = 1;
    const gf_gltf_node *node = &d->nodes[n];
    double local[16];
    gltf_node_matrix(node, local);
    gltf_mat_mul(mats + 16 * sp, local, m);
    if (node->mesh >= 0) {
      if (gf_array_grow((void **)&in, &icap, ni + 1, sizeof *in)) {
        st = gltf_nomem(r);
        goto out;
      }
      in[ni].mesh = node->mesh;
      memcpy(in[ni].m, m, sizeof m);
      ni++;
    }
    for (size_t c = node->child_count; c-- > 0;) {
      long long k = d->children[node->first_child + c];
      if (k < 0 || (size_t)k >= d->node_count) {
        st = gltf_fail(r, GF_ERR_FORMAT, "nodes[%lld].children[%zu]: %lld names no node", n, c, k);
        goto out;
      }
      if (seen[k] || sp >= cap) {
        st = gltf_fail(r, GF_ERR_FORMAT, "nodes[%lld]: reached twice (a cycle, or two parents)", k);
        goto out;
      }
      stack[sp] = k;
      memcpy(mats + 16 * sp, m, sizeof m);
      sp++;
    }
  }
out:
  free(child);
  free(seen);
  free(stack);
  free(mats);
  if (st) {
    free(in);
    return st;
  }
  *out = in;
  *count = ni;
  return GF_OK;
}

static const char *const known_required[] = {
    "KHR_draco_mesh_compression", "KHR_mesh_quantization", "EXT_meshopt_compression",
    "KHR_meshopt_compression",    "KHR_texture_transform", "KHR_texture_basisu",
    "EXT_texture_webp",           "KHR_materials_unlit",   "KHR_materials_emissive_strength",
    "KHR_lights_punctual"};

/* --mesh: an index (decimal digits only) or a name. A value that can be
 * neither (empty, over 1000 bytes, control characters, an index beyond
 * any count) is the caller's mistake, GF_ERR_ARGUMENT; a well-formed one
 * that names no mesh of this file is the input's, GF_ERR_INVALID. */
static gf_status pick_mesh(reader *r, const char *sel, long long *out) {
  gf_gltf_doc *d = r->doc;
  size_t n = strlen(sel), digits = 0;
  int control = 0;
  for (size_t k = 0; k < n; k++) {
    digits += isdigit((unsigned char)sel[k]) != 0;
    control |= (unsigned char)sel[k] < 0x20 || sel[k] == 0x7f;
  }
  if (n == 0 || n > 1000 || control)
    return gf_error_set(r->err, GF_ERR_ARGUMENT,
                        "--mesh: '%.100s' is neither a mesh index nor a mesh name", sel);
  if (digits == n) {
    errno = 0;
    char *end;
    long long v = strtoll(sel, &end, 10);
    if (errno || *end)
      return gf_error_set(r->err, GF_ERR_ARGUMENT, "--mesh: index %.100s is out of range", sel);
    if ((size_t)v >= d->mesh_count)
      return gf_error_set(r->err, GF_ERR_INVALID, "%s: --mesh %lld: the file has %zu meshes",
                          r->name, v, d->mesh_count);
    *out = v;
    return GF_OK;
  }
  for (size_t i = 0; i < d->mesh_count; i++)
    if (d->meshes[i].name && strcmp(d->meshes[i].name, sel) == 0) {
      *out = (long long)i;
      return GF_OK;
    }
  return gf_error_set(r->err, GF_ERR_INVALID, "%s: --mesh '%.100s': no mesh of that name", r->name,
                      sel);
}

/* What every read checks first: the parser and the scan agree, the required
 * extensions are known, every buffer view fits its buffer. */
gf_status gltf_check_doc(reader *r) {
  gf_gltf_doc *d = r->doc;
  if (d->buffer_count != r->buffer_count)
    return gltf_fail(r, GF_ERR_FORMAT, "buffers: the parser saw %zu buffers, the scan %zu",
                     d->buffer_count, r->buffer_count);
  if (d->mesh_count != r->mesh_count)
    return gltf_fail(r, GF_ERR_FORMAT, "meshes: the parser saw %zu meshes, the scan %zu",
                     d->mesh_count, r->mesh_count);
  for (size_t i = 0, k = 0; i < d->mesh_count; i++) {
    const gf_gltf_mesh *me = &d->meshes[i];
    for (size_t p = 0; p < me->primitive_count; p++, k++) {
      if (k >= r->prim_count || r->prims[k].mesh != i || r->prims[k].prim != p)
        return gltf_fail(r, GF_ERR_FORMAT,
                         "meshes[%zu].primitives[%zu]: the parser and the scan "
                         "disagree",
                         i, p);
      d->primitives[me->first_primitive + p].indices = r->prims[k].indices;
    }
  }
  for (size_t i = 0; i < d->extensions_required_count; i++) {
    int known = 0;
    for (size_t k = 0; k < sizeof known_required / sizeof known_required[0]; k++)
      known |= strcmp(d->extensions_required[i], known_required[k]) == 0;
    if (!known)
      return gltf_fail(r, GF_ERR_UNSUPPORTED, "extensionsRequired[%zu]: '%.100s' is not supported",
                       i, d->extensions_required[i]);
  }
  gf_status st = gltf_check_views(r);
  if (st)
    return st;
  r->decoded = calloc(d->view_count ? d->view_count : 1, sizeof *r->decoded);
  if (!r->decoded)
    return gltf_nomem(r);
  return GF_OK;
}

gf_status gltf_instances(reader *r, const gf_mesh_read_options *o, instance **out,
                         size_t *count) {
  gf_gltf_doc *d = r->doc;
  *out = NULL;
  *count = 0;
  instance *in = NULL;
  size_t ni = 0;
  gf_status st = gltf_collect(r, &in, &ni);
  if (st)
    return st;
  if (o && o->mesh) {
    long long mi = -1;
    st = pick_mesh(r, o->mesh, &mi);
    if (st) {
      free(in);
      return st;
    }
    /* Its first instance in the scene, or the mesh as stored. */
    size_t k = 0;
    while (k < ni && in[k].mesh != mi)
      k++;
    if (k == ni) {
      static const double I[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
      if (!in && !(in = malloc(sizeof *in)))
        return gltf_nomem(r);
      memcpy(in[0].m, I, sizeof I);
    } else {
      in[0] = in[k];
    }
    in[0].mesh = mi;
    ni = 1;
  }
  if (ni == 0) {
    free(in);
    return gltf_fail(r, GF_ERR_FORMAT, "the default scene has no mesh");
  }
  for (size_t k = 0; k < ni; k++)
    if (in[k].mesh < 0 || (size_t)in[k].mesh >= d->mesh_count) {
      st = gltf_fail(r, GF_ERR_FORMAT, "a node names meshes[%lld], which does not exist (%zu)",
                     in[k].mesh, d->mesh_count);
      free(in);
      return st;
    }
  *out = in;
  *count = ni;
  return GF_OK;
}

static gf_status read_doc(reader *r, const gf_mesh_read_options *o, gf_mesh **out) {
  instance *in = NULL;
  size_t ni = 0;
  gf_status st = gltf_check_doc(r);
  if (!st)
    st = gltf_instances(r, o, &in, &ni);
  if (st)
    return st;
  int any = 0, uv = 0, nrm = 0, col = 0;
  for (size_t k = 0; k < ni; k++)
    gltf_attributes_of(r, in[k].mesh, &any, &uv, &nrm, &col);
  r->want_uv = uv;
  r->want_nrm = nrm;
  r->want_col = col;
  for (size_t k = 0; k < ni && !st; k++)
    st = gltf_add_mesh(r, in[k].mesh, in[k].m);
  free(in);
  if (st)
    return st;
  gf_mesh *m = NULL;
  st = gf_mesh_create(
      r->nv, r->nf, (uv ? GF_MESH_UV : 0) | (nrm ? GF_MESH_NORMAL : 0) | (col ? GF_MESH_COLOR : 0),
      &m, r->err);
  if (st) {
    gf_error_prefix(r->err, r->name);
    return st;
  }
  if (r->nv) {
    memcpy(m->positions, r->pos, 3 * r->nv * sizeof(double));
    if (uv)
      memcpy(m->uv, r->uv, 2 * r->nv * sizeof(double));
    if (nrm)
      memcpy(m->normals, r->nrm, 3 * r->nv * sizeof(float));
    if (col)
      memcpy(m->colors, r->col, 3 * r->nv * sizeof(float));
  }
  if (r->nf)
    memcpy(m->faces, r->faces, 3 * r->nf * sizeof(uint32_t));
  m->uv_conflicts = r->uv_conflicts;
  *out = m;
  return GF_OK;
}

void gltf_reader_free(reader *r) {
  for (size_t i = 0; r->buffers && i < r->buffer_count; i++) {
    free(r->buffers[i].uri);
    free(r->buffers[i].owned);
  }
  free(r->buffers);
  free(r->prims);
  for (size_t i = 0; r->images && i < r->image_count; i++) {
    free(r->images[i].uri);
    free(r->images[i].mime_type);
  }
  free(r->images);
  if (r->decoded)
    for (size_t i = 0; i < r->doc->view_count; i++)
      free(r->decoded[i]);
  free(r->decoded);
  mesh_gltf_doc_free(r->doc);
  free(r->pos);
  free(r->uv);
  free(r->nrm);
  free(r->col);
  free(r->faces);
  free(r->hash);
}

gf_status gltf_parse(reader *r, const void *data, size_t size, int load) {
  const char *json = data;
  size_t json_size = size;
  gf_status st = GF_OK;
  if (size >= 4 && memcmp(data, "glTF", 4) == 0) {
    r->is_glb = 1;
    st = gltf_glb_split(r, data, size, &json, &json_size);
  }
  char *text = NULL;
  size_t text_size = 0;
  if (!st)
    st = gltf_json_buffers(r, json, json_size, &text, &text_size);
  if (!st && load)
    st = gltf_load_buffers(r);
  if (!st)
    st = mesh_tinygltf_parse(text, text_size, r->name, &r->doc, r->err);
  free(text);
  return st;
}

gf_status mesh_gltf_read(const void *data, size_t size, const char *name, const char *dir,
                         const gf_mesh_read_options *options, size_t max_elements, gf_mesh **out,
                         gf_error *err) {
  *out = NULL;
  reader r = {0};
  r.name = name;
  r.dir = dir;
  r.err = err;
  r.max_elements = max_elements;
  r.max_bytes = options && options->max_bytes ? options->max_bytes : (size_t)4 << 30;
  r.input_size = size;
  r.keep_vertices = options && options->gltf_keep_vertices;
  gf_status st = gltf_parse(&r, data, size, 1);
  if (!st)
    st = read_doc(&r, options, out);
  gltf_reader_free(&r);
  return st;
}
