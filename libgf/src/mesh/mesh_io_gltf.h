/* The C side of the glTF 2.0 reader (mesh_read_gltf.c) and its two C++
 * adapters (mesh_io_gltf.cpp): tinygltf parses the JSON into the plain
 * description below, and Draco decodes KHR_draco_mesh_compression data. No
 * C++ type crosses this header.
 *
 * tinygltf never sees a buffer's bytes: mesh_read_gltf.c rewrites every
 * buffer's "uri" to a private name and its "byteLength" to 1 before the
 * JSON reaches it, and the adapter's file callbacks answer only those names
 * (one byte each) and refuse every other path, so tinygltf opens no file
 * and holds no copy of the data. Every number below is as the JSON holds
 * it; nothing here has been checked against the buffers yet (that is
 * mesh_read_gltf.c's job). -1 means "absent" for every index. */
#ifndef GF_MESH_IO_GLTF_H
#define GF_MESH_IO_GLTF_H

#include <stddef.h>
#include <stdint.h>

#include "gf/mesh.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct gf_gltf_meshopt {
  long long buffer;
  size_t byte_offset, byte_length, byte_stride, count;
  int mode;   /* 0 ATTRIBUTES, 1 TRIANGLES, 2 INDICES, -1 unknown */
  int filter; /* 0 NONE, 1 OCTAHEDRAL, 2 QUATERNION, 3 EXPONENTIAL, -1 unknown */
} gf_gltf_meshopt;

typedef struct gf_gltf_view {
  long long buffer;
  size_t byte_offset, byte_length, byte_stride; /* stride 0: tightly packed */
  int has_meshopt;
  gf_gltf_meshopt meshopt;
} gf_gltf_view;

typedef struct gf_gltf_accessor {
  long long view; /* -1: all zeros (then sparse) */
  size_t byte_offset;
  int component_type; /* 5120..5126 as the JSON says */
  int normalized;
  size_t count;
  int components; /* 1..4, 4/9/16 for MAT2/3/4; 0 for an unknown type */
  long long sparse_count; /* 0: not sparse */
  long long sparse_indices_view, sparse_values_view;
  long long sparse_indices_offset, sparse_values_offset;
  int sparse_indices_type;
} gf_gltf_accessor;

typedef struct gf_gltf_primitive {
  int mode;
  long long indices, position, normal, texcoord, color, material;
  int has_draco;
  long long draco_view;
  long long draco_position, draco_normal, draco_texcoord, draco_color; /* unique ids */
} gf_gltf_primitive;

typedef struct gf_gltf_mesh {
  char *name;
  size_t first_primitive, primitive_count;
} gf_gltf_mesh;

typedef struct gf_gltf_node {
  char *name;
  long long mesh;
  size_t first_child, child_count; /* into gf_gltf_doc.children */
  int has_matrix;
  double matrix[16]; /* column-major, as stored */
  double translation[3], rotation[4], scale[3];
  int has_instancing; /* EXT_mesh_gpu_instancing */
} gf_gltf_node;

typedef struct gf_gltf_scene {
  size_t first_node, node_count; /* into gf_gltf_doc.scene_nodes */
} gf_gltf_scene;

/* baseColorTexture: the texture, its uv set and KHR_texture_transform, and
 * baseColorFactor. */
typedef struct gf_gltf_material {
  long long base_texture;  /* textures[] index; -1: no base-colour texture */
  long long base_texcoord; /* -1: no base-colour texture */
  int has_transform;
  double offset[2], scale[2], rotation;
  double base_factor[4]; /* (1, 1, 1, 1) when absent; as stored otherwise */
  int bad_factor;        /* present but not 4 numbers */
} gf_gltf_material;

typedef struct gf_gltf_doc {
  size_t buffer_count;
  gf_gltf_view *views;
  size_t view_count;
  gf_gltf_accessor *accessors;
  size_t accessor_count;
  gf_gltf_primitive *primitives;
  size_t primitive_count;
  gf_gltf_mesh *meshes;
  size_t mesh_count;
  gf_gltf_node *nodes;
  size_t node_count;
  long long *children;
  size_t children_count;
  gf_gltf_scene *scenes;
  size_t scene_count;
  long long *scene_nodes;
  size_t scene_nodes_count;
  gf_gltf_material *materials;
  size_t material_count;
  long long default_scene; /* -1: none */
  char **extensions_used, **extensions_required;
  size_t extensions_used_count, extensions_required_count;
  size_t image_count, texture_count;
  long long *texture_sources; /* per texture: its "source" image, -1 when absent */
} gf_gltf_doc;

/* Parses rewritten glTF JSON (`json`, `size` bytes) with tinygltf. Messages
 * name `name`. GF_ERR_FORMAT with tinygltf's first error line. */
gf_status mesh_tinygltf_parse(const char *json, size_t size, const char *name, gf_gltf_doc **out,
                             gf_error *err);
void mesh_gltf_doc_free(gf_gltf_doc *doc);

/* A decoded KHR_draco_mesh_compression primitive: point_count points, each
 * attribute as float32 (position 3, normal 3, texcoord 2, color 4 with alpha
 * 1 when absent), NULL when its unique id was -1; faces as point indices. */
typedef struct gf_gltf_draco {
  size_t point_count, face_count;
  float *position, *normal, *texcoord, *color;
  uint32_t *faces;
} gf_gltf_draco;

/* Decodes `size` bytes of Draco mesh data; `where` (e.g. "meshes[0].primitives[1]")
 * goes into messages. Counts above max_elements fail with GF_ERR_LIMIT. */
gf_status mesh_gltf_draco_decode(const void *data, size_t size, const char *name,
                                const char *where, const long long ids[4], size_t max_elements,
                                gf_gltf_draco *out, gf_error *err);
void mesh_gltf_draco_free(gf_gltf_draco *d);

/* The whole glTF reader (mesh_read_gltf.c): `data` is a .gltf or .glb file;
 * `dir` the folder its relative URIs resolve in, or NULL to refuse every
 * URI but data: (reading from memory or standard input). */
gf_status mesh_gltf_read(const void *data, size_t size, const char *name, const char *dir,
                        const gf_mesh_read_options *options, size_t max_elements, gf_mesh **out,
                        gf_error *err);

/* A mesh file's input (gf_mesh_read, gf_mesh_read_base_color): its bytes
 * (*data, gf_free() it), the name messages use ("standard input" for "-"),
 * and the folder its relative URIs resolve in (*dir, NULL for standard
 * input; free() it). */
gf_status mesh_read_input(const char *path, const gf_mesh_read_options *options, void **data,
                          size_t *size, const char **name, char **dir, gf_error *err);

/* glTF sniffing: 1 for the GLB magic or a JSON object with an "asset" key. */
int mesh_gltf_sniff(const void *data, size_t size);

#ifdef __cplusplus
}
#endif
#endif
