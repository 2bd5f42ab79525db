/* The glTF reader's shared state (mesh_read_gltf*.c), internal to
 * libgf/src/mesh/. The steps of a read, each one function, in order:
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
 * ...". Files: mesh_read_gltf.c (the driver and the scene walk),
 * mesh_read_gltf_json.c (1-2), mesh_read_gltf_buffers.c (3-4, URIs and
 * EXT_meshopt_compression), mesh_read_gltf_accessor.c (5),
 * mesh_read_gltf_prim.c (6, KHR_draco_mesh_compression),
 * mesh_read_gltf_summary.c (gf-inspect's summary). */
#ifndef GF_MESH_READ_GLTF_H
#define GF_MESH_READ_GLTF_H

#include <stddef.h>
#include <stdint.h>

#include "common/array.h"
#include "gf/mesh.h"
#include "mesh_io_gltf.h"

typedef struct buffer {
  size_t byte_length;        /* as declared */
  const unsigned char *data; /* byte_length bytes, or NULL: no data */
  void *owned;               /* malloc'd storage behind data, if ours */
  int has_uri;
  char *uri;              /* JSON-unescaped */
  size_t uri_at, uri_end; /* the uri string token, in the JSON */
  size_t length_at, length_end;
  size_t object_at; /* just after the object's '{' */
} buffer;

typedef struct reader {
  const char *name;
  const char *dir;
  gf_error *err;
  size_t max_elements, max_bytes, input_size;
  size_t decoded_bytes; /* meshopt output so far, bounded */
  const unsigned char *bin;
  size_t bin_size;
  int is_glb;
  buffer *buffers;
  size_t buffer_count;
  /* Every primitive's "indices", from the scan (tinygltf refuses an indices
   * accessor without a bufferView, which KHR_draco_mesh_compression uses, so
   * the key is renamed before it parses and the value taken from here). */
  struct scanned_prim {
    size_t mesh, prim;
    long long indices;
    size_t key_at; /* the key's opening quote */
  } * prims;
  size_t prim_count, prim_cap;
  size_t mesh_count;
  /* "images" is renamed too: tinygltf would decode data: URIs and index the
   * (stand-in) buffers for bufferView images. The scan keeps what gf's own
   * image reader (mesh_read_gltf_image.c) needs. */
  size_t images_key_at, image_count, image_cap;
  struct scanned_image {
    char *uri;       /* JSON-unescaped, or NULL */
    char *mime_type; /* or NULL */
    long long view;  /* bufferView, -1 when absent, -2 when not an index */
  } * images;
  gf_gltf_doc *doc;
  unsigned char **decoded; /* per view: meshopt output, or NULL */
  /* The output, grown as primitives are added. */
  double *pos;
  double *uv;
  float *nrm, *col;
  uint32_t *faces;
  size_t nv, nf, cap_v, cap_f;
  int want_uv, want_nrm, want_col;
  int keep_vertices; /* no merging by position */
  size_t uv_conflicts;
  /* Position hash for merging within one mesh instance. */
  uint32_t *hash;
  size_t hash_cap, hash_first; /* holds vertices hash_first.. only */
} reader;

gf_status gltf_fail(reader *r, gf_status st, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
gf_status gltf_nomem(reader *r);

static inline uint32_t rd32(const unsigned char *p) {
  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The value of a hexadecimal digit, or -1. */
int gltf_hexval(int c);

/* Steps 1 to 3 and tinygltf's parse into r->doc; `load`: whether buffers
 * are loaded (not for the summary, which reads no data). */
gf_status gltf_parse(reader *r, const void *data, size_t size, int load);
/* 1. The GLB container: its JSON and BIN chunks (r->bin). */
gf_status gltf_glb_split(reader *r, const unsigned char *d, size_t size, const char **json,
                         size_t *json_size);
/* 2. The JSON scan: the buffers' and primitives' keys, and the rewritten
 * JSON tinygltf parses (*out, malloc'd). */
gf_status gltf_json_buffers(reader *r, const char *s, size_t n, char **out, size_t *out_size);
/* 3. Every buffer's bytes. */
gf_status gltf_load_buffers(reader *r);
/* The bytes of a URI (data: or a file inside the glTF's folder, read with
 * the buffers' rules and limit); `what`[i] names it in messages (e.g.
 * "images", 0). *out is malloc'd. */
gf_status gltf_uri_bytes(reader *r, const char *what, size_t i, const char *uri,
                         unsigned char **out, size_t *len);
/* 4. Every buffer view and meshopt source against its buffer. */
gf_status gltf_check_views(reader *r);
/* The bytes of view i (decoding EXT_meshopt_compression on first use);
 * `user` names the referrer in messages. */
gf_status gltf_view_bytes(reader *r, long long i, const char *user, const unsigned char **out,
                          size_t *len);
/* 5. Accessor k as binary64, `limit` elements at most. */
gf_status gltf_read_accessor(reader *r, long long k, size_t limit, double **out, size_t *count,
                             int *components);

/* 6. Mesh mi's primitives, transformed by m, into the output. */
gf_status gltf_add_mesh(reader *r, long long mi, const double m[16]);
/* Which attributes mesh mi's primitives have, all (*any: some) of them. */
void gltf_attributes_of(reader *r, long long mi, int *any, int *uv, int *nrm, int *col);
void gltf_mat_mul(const double a[16], const double b[16], double out[16]);
void gltf_node_matrix(const gf_gltf_node *n, double m[16]);

/* Instances of the default scene, depth first, as (mesh, world matrix). */
typedef struct instance {
  long long mesh;
  double m[16];
} instance;

/* The instances of the default scene, depth first (*out malloc'd). */
gf_status gltf_collect(reader *r, instance **out, size_t *count);
/* What every read checks first, after the parse: the parser and the scan
 * agree, the required extensions are known, every view fits its buffer. */
gf_status gltf_check_doc(reader *r);
/* The instances gf_mesh_read reads with these options: the default scene's,
 * or the one --mesh picks (*out malloc'd, *count >= 1). */
gf_status gltf_instances(reader *r, const gf_mesh_read_options *o, instance **out, size_t *count);
/* The base-colour texture of the given instances' primitives
 * (mesh_read_gltf_image.c). */
gf_status gltf_base_color(reader *r, const instance *in, size_t count, gf_mesh_texture **out);
void gltf_reader_free(reader *r);

#endif
