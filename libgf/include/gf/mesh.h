/* gf/mesh.h - indexed triangle meshes: reading, writing, validation, topology.
 *
 * A gf_mesh is a plain struct the caller may read and fill directly. Positions
 * are double precision in memory (every later stage computes in double where
 * it matters). The OBJ, PLY, OFF and STL readers are OpenMesh's, which parse
 * every value as float32; gf's own pass over OBJ, OFF and PLY files keeps
 * their positions in double and puts them in place of OpenMesh's (STL and
 * Draco positions are float32; uv, normals and colors float32 everywhere:
 * formats/mesh.md, section 3). NaN and infinite positions are kept; validation
 * counts them.
 *
 * Faces are counter-clockwise triangles (v0, v1, v2) seen from outside.
 * Polygons in the input are split into fans at read time.
 *
 * Safe on untrusted input: every reader bounds its allocations by the input's
 * size and the limits in gf_mesh_read_options, and reports malformed data as
 * GF_ERR_FORMAT with the file name and the line or byte offset.
 */
#ifndef GF_MESH_H
#define GF_MESH_H

#include <stdint.h>
#include <stddef.h>
#include "gf/status.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The largest vertex or face count any libgf call accepts (2^28). */
#define GF_MESH_MAX_ELEMENTS ((size_t)1 << 28)

enum gf_mesh_attribute {
  GF_MESH_UV = 1u << 0,     /* uv: 2 doubles per vertex */
  GF_MESH_NORMAL = 1u << 1, /* normal: 3 floats per vertex */
  GF_MESH_COLOR = 1u << 2   /* color: 3 floats per vertex, linear RGB in [0,1] */
};

typedef struct gf_mesh {
  size_t vertex_count;
  size_t face_count;
  double *positions; /* 3 * vertex_count: x y z */
  double *uv;        /* 2 * vertex_count or NULL */
  float *normals;    /* 3 * vertex_count or NULL */
  float *colors;     /* 3 * vertex_count or NULL */
  uint32_t *faces;   /* 3 * face_count vertex indices */
  /* Set by readers: how many vertices received two different uv values
   * from different corners (normals also keep the first, uncounted) (OBJ "f v/vt"). The first one is kept; the
   * mesh's connectivity always follows positions, never texture seams. */
  size_t uv_conflicts;
} gf_mesh;

/* Allocates a mesh with zeroed arrays for the given counts; `attributes` is a
 * mask of gf_mesh_attribute. Counts above GF_MESH_MAX_ELEMENTS fail with
 * GF_ERR_LIMIT. Free with gf_mesh_free(). */
GF_API gf_status gf_mesh_create(size_t vertex_count, size_t face_count, unsigned attributes,
                                gf_mesh **out, gf_error *err);

/* Frees a mesh and all its arrays; accepts NULL. */
GF_API void gf_mesh_free(gf_mesh *mesh);

/* Deep copy. */
GF_API gf_status gf_mesh_clone(const gf_mesh *mesh, gf_mesh **out, gf_error *err);

/* Axis-aligned bounding box of the vertices that faces reference (all
 * vertices when there are no faces). Returns 0 for an empty mesh. */
GF_API int gf_mesh_bounds(const gf_mesh *mesh, double min[3], double max[3]);

/* ---- Input and output ------------------------------------------------ */

typedef enum gf_mesh_format {
  GF_MESH_FORMAT_AUTO = 0, /* sniff the content (reading) or the name (writing) */
  GF_MESH_FORMAT_OBJ,
  GF_MESH_FORMAT_PLY,
  GF_MESH_FORMAT_OFF,
  GF_MESH_FORMAT_STL,
  GF_MESH_FORMAT_DRACO,
  GF_MESH_FORMAT_GLTF /* glTF 2.0: .gltf (JSON) and .glb (binary); written as .glb */
} gf_mesh_format;

/* "obj", "ply", "off", "stl", "drc", "gltf"; "auto" for GF_MESH_FORMAT_AUTO. */
GF_API const char *gf_mesh_format_name(gf_mesh_format format);

/* Parses a name as printed by gf_mesh_format_name ("draco" and "glb" are
 * accepted too).
 * Returns GF_MESH_FORMAT_AUTO for an unknown name and sets *ok to 0. */
GF_API gf_mesh_format gf_mesh_format_from_name(const char *name, int *ok);

/* Identifies a mesh format from the first bytes of a file (and its total size,
 * which a binary STL's triangle count must match). GF_MESH_FORMAT_AUTO when it
 * is none of them. */
GF_API gf_mesh_format gf_mesh_format_sniff(const void *data, size_t size);

/* The format a file name's extension names, or GF_MESH_FORMAT_AUTO. */
GF_API gf_mesh_format gf_mesh_format_from_path(const char *path);

typedef struct gf_mesh_read_options {
  gf_mesh_format format; /* 0: sniff the content */
  size_t max_bytes;      /* 0: 4 GiB */
  size_t max_elements;   /* 0: GF_MESH_MAX_ELEMENTS; counts above it fail */
  /* glTF only: NULL reads every mesh instance of the default scene, each
   * transformed by its node's world matrix (formats/mesh.md); otherwise a
   * mesh index ("2") or name, read with the world matrix of its first
   * instance in the scene (as stored when it has none). */
  const char *mesh;
  /* glTF only: 0 merges the vertices of one mesh instance whose positions
   * are bitwise equal (glTF splits vertices at uv seams and normal creases;
   * gf's connectivity follows positions, as for OBJ); 1 keeps every glTF
   * vertex as stored (a .glb gf-param wrote keeps its cut). */
  int gltf_keep_vertices;
} gf_mesh_read_options;

/* Reads a mesh; path "-" reads standard input (every format can be sniffed,
 * so options->format is needed only to override the sniffing). options may be
 * NULL. A .gltf may name external buffer files relative to its own folder
 * (never outside it); from standard input or memory only data: URIs and the
 * GLB BIN chunk are read. The mesh is returned as stored: no welding, repair or reordering;
 * unreferenced vertices are kept. Free with gf_mesh_free(). */
GF_API gf_status gf_mesh_read(const char *path, const gf_mesh_read_options *options,
                              gf_mesh **out, gf_error *err);

/* Same, from memory; `name` is used in messages only. */
GF_API gf_status gf_mesh_read_memory(const void *data, size_t size, const char *name,
                                     const gf_mesh_read_options *options, gf_mesh **out,
                                     gf_error *err);

/* The structure of a glTF file, as gf-inspect summarizes it. Only the JSON
 * (and the GLB container) is read: no buffer, no URI. */
typedef struct gf_gltf_summary {
  size_t meshes, primitives, nodes, scenes, materials, images, accessors, buffer_views, buffers;
  size_t instances;         /* mesh instances in the default scene (what is read) */
  size_t draco_primitives;  /* primitives with KHR_draco_mesh_compression */
  size_t meshopt_views;     /* bufferViews with EXT_meshopt_compression */
  int binary;               /* 1 for .glb */
  char extensions_used[512];     /* comma-separated, truncated with "..." */
  char extensions_required[512];
} gf_gltf_summary;

/* Fills *out for a .gltf or .glb held in memory; `name` is for messages.
 * GF_ERR_FORMAT for what gf_mesh_read would also refuse as malformed JSON,
 * GLB or node graph. */
GF_API gf_status gf_mesh_gltf_summary(const void *data, size_t size, const char *name,
                                      gf_gltf_summary *out, gf_error *err);

/* A glTF material's base-colour texture, decoded: width x height linear RGB,
 * row 0 the image's bottom row, so that gf_gimage_texture (gf/gimage.h),
 * which puts v = 1 at row 0, samples it at glTF's TEXCOORD_0 (whose v runs
 * down the image) as glTF does. */
typedef struct gf_mesh_texture {
  uint32_t width, height;
  float *rgb;      /* 3 * width * height */
  char source[48]; /* the JSON path it came from, e.g. "images[0]" */
} gf_mesh_texture;

/* The base-colour texture (pbrMetallicRoughness.baseColorTexture) of the
 * primitives gf_mesh_read(path, options) reads from a .gltf or .glb: a PNG or
 * JPEG image held in a bufferView, a data: URI or a file inside the glTF's
 * folder (confined as buffers are), decoded from sRGB to linear (libpng,
 * libjpeg), times the RGB of baseColorFactor. The primitives must agree on
 * one texture and factor and read it through TEXCOORD_0. Fails with one
 * message naming the file and the JSON path: GF_ERR_INVALID when no
 * primitive has a base-colour texture, GF_ERR_FORMAT for a bad or short
 * image, GF_ERR_LIMIT for one over 16384 pixels a side, GF_ERR_UNSUPPORTED
 * for another image type, a texture set other than 0, primitives with
 * different textures, or a file that is no glTF. Free with
 * gf_mesh_texture_free(). */
GF_API gf_status gf_mesh_read_base_color(const char *path, const gf_mesh_read_options *options,
                                         gf_mesh_texture **out, gf_error *err);
GF_API void gf_mesh_texture_free(gf_mesh_texture *texture);

typedef struct gf_mesh_write_options {
  gf_mesh_format format; /* 0: from the path's extension; OBJ or PLY */
  int binary;            /* PLY: 1 for binary little-endian, 0 for ASCII */
  const char *comment;   /* one line written into the header, or NULL */
} gf_mesh_write_options;

/* Writes OBJ (with "vt" and "f v/vt" when the mesh has uv, "vn" for normals)
 * or PLY (ASCII or binary; properties x y z [nx ny nz] [u v] [red green blue]).
 * Numbers are written with the shortest round-trip precision, so reading the
 * file back gives the same doubles (libgf's own readers give back the same
 * positions bitwise; uv rounded to float32, exact for float32 values).
 * Atomic (gf/io.h); path "-" writes to standard output. */
GF_API gf_status gf_mesh_write(const char *path, const gf_mesh *mesh,
                               const gf_mesh_write_options *options, gf_error *err);

/* ---- Validation ------------------------------------------------------ */

typedef struct gf_mesh_defects {
  size_t nonfinite_vertices;     /* a NaN or infinite coordinate (referenced or not) */
  size_t nonfinite_attributes;   /* NaN or infinite uv, normal or color */
  size_t out_of_range_indices;   /* face corners that name no vertex */
  size_t repeated_index_faces;   /* faces that use one vertex twice */
  size_t zero_area_faces;        /* area <= 1e-12 * bbox diagonal^2 (repeated_index included) */
  size_t duplicate_faces;        /* the same vertex set as an earlier face */
  size_t unreferenced_vertices;  /* used by no face */
  size_t duplicate_vertices;     /* referenced, bitwise equal position to an earlier one */
  size_t nonmanifold_edges;      /* undirected edges with more than two faces */
  size_t nonmanifold_vertices;   /* vertices whose faces form more than one fan */
  size_t inconsistent_edges;     /* interior edges whose two faces use it in one direction */
} gf_mesh_defects;

/* Counts every defect above. Never fails on a well-formed struct: indices out
 * of range are counted, and the faces holding them are skipped by the
 * geometric and topological counts. */
GF_API gf_status gf_mesh_validate(const gf_mesh *mesh, gf_mesh_defects *defects,
                                  gf_error *err);

/* Masks for gf_mesh_require(): the defects a stage refuses. */
enum gf_mesh_requirement {
  GF_REQUIRE_FINITE = 1u << 0,            /* no NaN/Inf positions or attributes */
  GF_REQUIRE_VALID_INDICES = 1u << 1,     /* every index names a vertex */
  GF_REQUIRE_NO_REPEATED_INDEX = 1u << 2, /* no face uses a vertex twice */
  GF_REQUIRE_NO_ZERO_AREA = 1u << 3,
  GF_REQUIRE_NO_DUPLICATE_FACES = 1u << 4,
  GF_REQUIRE_MANIFOLD = 1u << 5, /* no non-manifold edges or vertices */
  GF_REQUIRE_ORIENTED = 1u << 6, /* consistent winding */
  GF_REQUIRE_UV = 1u << 7,       /* the mesh has uv */
  GF_REQUIRE_BASIC = (1u << 0) | (1u << 1) | (1u << 2)
};

/* Validates and fails with GF_ERR_INVALID when a required property is
 * violated; the message names `name`, each violated defect and its count,
 * e.g. "bunny.obj: 6 non-manifold vertices, 2 non-manifold edges". */
GF_API gf_status gf_mesh_require(const gf_mesh *mesh, unsigned requirements, const char *name,
                                 gf_error *err);

/* ---- Topology -------------------------------------------------------- */

typedef struct gf_component {
  size_t faces;
  size_t vertices;       /* referenced vertices */
  size_t edges;          /* distinct undirected edges */
  size_t boundary_loops; /* closed chains of edges with exactly one face */
  long euler;            /* V - E + F */
  long genus;            /* (2 - euler - boundary_loops) / 2; -1 when not manifold */
  int manifold;
  double area;
} gf_component;

typedef struct gf_topology {
  size_t vertices;          /* referenced vertices */
  size_t edges;             /* distinct undirected edges */
  size_t faces;             /* faces with in-range indices */
  size_t boundary_edges;    /* edges with exactly one face */
  size_t boundary_loops;
  size_t nonmanifold_edges;
  size_t nonmanifold_vertices;
  size_t inconsistent_edges; /* interior edges both faces run the same way */
  long euler;               /* V - E + F over the whole mesh */
  long genus;               /* summed over components; -1 when not manifold */
  int manifold;             /* no non-manifold edge or vertex, no repeated index */
  int oriented;             /* neighbouring faces wound consistently */
  size_t component_count;
  gf_component *components; /* component_count entries, largest (faces) first */
  uint32_t *face_component; /* face_count entries: index into components, or
                               UINT32_MAX for a face with an invalid index */
} gf_topology;

/* Computes connected components (through shared vertices), boundary loops,
 * Euler characteristic and genus per component, and manifoldness. A boundary
 * loop is traced through each vertex's fan, so two loops that touch at a
 * pinched vertex still count as two. Free with gf_topology_free(). */
GF_API gf_status gf_mesh_topology(const gf_mesh *mesh, gf_topology **out, gf_error *err);

GF_API void gf_topology_free(gf_topology *topology);

/* Returns a new mesh holding only component `index` of `topology` (a
 * component of `mesh`), its vertices renumbered in order of first use.
 * *vertex_map, when non-NULL, receives a malloc'd array (free with gf_free)
 * mapping each new vertex to its index in `mesh`. */
GF_API gf_status gf_mesh_extract_component(const gf_mesh *mesh, const gf_topology *topology,
                                           size_t index, gf_mesh **out, uint32_t **vertex_map,
                                           gf_error *err);

#ifdef __cplusplus
}
#endif
#endif
