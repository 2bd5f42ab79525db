/* gf/gimage.h - geometry images (Gu, Gortler and Hoppe 2002).
 *
 * A geometry image is an N x N grid of surface points resampled from a mesh
 * parameterized onto the unit square (gf-param's output). Pixel (x, y), x to
 * the right and y down the data window, holds the surface point at
 * uv = (x / (N-1), y / (N-1)); the square's border is sampled exactly.
 *
 * Its triangle mesh (what gf-field intersects and gf-view rasterizes): each
 * pixel quad with corners p00 = (x, y), p10 = (x+1, y), p11 = (x+1, y+1) and
 * p01 = (x, y+1) is split along the p00-p11 diagonal into the triangles
 * (p00, p10, p11) and (p00, p11, p01). Quad (x, y), 0 <= x, y < N-1, gives
 * triangles 2 * (y * (N-1) + x) and 2 * (y * (N-1) + x) + 1, in that order.
 * Within triangle (a, b, c) with barycentrics (1-s-t, s, t) the surface uv is
 * the same combination of the three pixels' uv.
 *
 * Seams: the border of the square is walked by the perimeter coordinate
 * sigma in [0, 4), counter-clockwise from uv (0,0): bottom (sigma, 0), right
 * (1, sigma-1), top (3-sigma, 1), left (0, 4-sigma). On a closed surface each
 * cut edge lies twice on the border; the two copies of a maximal cut segment
 * are mirrored and have equal sigma length, their end points multiples of
 * 1/L (L a power of two, formats/mesh-uv.md). When L divides N-1 every
 * border pixel of one copy has a mate pixel on the other, and
 * gf_gimage_build() copies positions, normals and colors from the copy
 * that comes first in sigma to its mate, bitwise: the image's mesh is then
 * watertight wherever the input was closed (formats/gimage.md, section 4.3,
 * also says what happens when L does not divide N-1).
 *
 * File format: formats/gimage.md.
 */
#ifndef GF_GIMAGE_H
#define GF_GIMAGE_H

#include "gf/mesh.h"
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GF_GIMAGE_MIN_SIZE 2
#define GF_GIMAGE_MAX_SIZE 8192
/* The default N: N-1 = 256 is a multiple of every seam step L <= 256. */
#define GF_GIMAGE_DEFAULT_SIZE 257
/* The version this libgf writes in the gfGimageVersion attribute
 * (major * 100 + minor: 100 is 1.0). Readers accept any 1.x. */
#define GF_GIMAGE_FORMAT_VERSION 101

/* Frames. positions (and bbox_min/bbox_max) are in the image's LOCAL frame:
 * the surface point in the source mesh's own (object) coordinates is
 * origin + position, the sum taken in double. gf_gimage_build() puts the
 * origin at the centre of the source mesh's bounding box, so that the floats
 * hold positions of the object's own size, not of its distance from the
 * mesh's zero: float32 storage then costs 2^-24 of the object's size however
 * far it lies (formats/limits.md). Normals are directions: no frame. An
 * image made by gf_gimage_create(), or read from a file without gfOrigin,
 * has origin 0 (the local frame is the object's). */
typedef struct gf_gimage {
  uint32_t size;      /* N */
  float *positions;   /* 3 * N * N floats, pixel (x, y) at index 3 * (y * N + x); local frame */
  float *normals;     /* 3 * N * N unit normals, or NULL */
  float *colors;      /* 3 * N * N linear RGB, or NULL */
  double bbox_min[3]; /* bounding box of the positions (local frame) */
  double bbox_max[3];
  uint64_t source_hash; /* FNV-1a 64 of the source mesh's positions and faces; 0 if unknown */
  double origin[3];     /* the local frame's origin, in object coordinates */
} gf_gimage;

/* Allocates an N x N image; attributes is a mask of GF_MESH_NORMAL and
 * GF_MESH_COLOR (positions are always present). Free with gf_gimage_free(). */
GF_API gf_status gf_gimage_create(uint32_t size, unsigned attributes, gf_gimage **out,
                                  gf_error *err);

GF_API void gf_gimage_free(gf_gimage *image);

/* Recomputes bbox_min/bbox_max from the positions (local frame). */
GF_API void gf_gimage_update_bounds(gf_gimage *image);

/* FNV-1a 64 over the mesh's positions (each coordinate as the 8 bytes of its
 * IEEE binary64 value, little-endian) followed by its faces (each index as 4
 * bytes little-endian): the source_hash gf_gimage_build() records. */
GF_API uint64_t gf_gimage_source_hash(const gf_mesh *mesh);

/* ---- Resampling a parameterized mesh ------------------------------------ */

typedef struct gf_gimage_options {
  uint32_t size;           /* N; 0: GF_GIMAGE_DEFAULT_SIZE */
  unsigned omit;           /* mask of GF_MESH_NORMAL, GF_MESH_COLOR: channels to leave out.
                              Normals are otherwise always made; colors when the mesh has them */
  int threads;             /* 0: every online core. The output does not depend on it */
  gf_progress_fn progress; /* may be NULL */
  void *progress_user;
} gf_gimage_options;

/* What gf_gimage_build() found and did. */
typedef struct gf_gimage_report {
  size_t zero_area_faces;      /* uv triangles of zero area (they cover no pixel) */
  double uv_area;              /* sum of the uv triangles' areas (1 for a cover of the square) */
  size_t snapped_pixels;       /* pixels on an input vertex's uv: hold its position exactly */
  size_t outside_pixels;       /* pixels a hair outside every triangle, clamped to the nearest */
  uint32_t seam_step;          /* L: the smallest power of two whose multiples hold every
                                  seam segment's end points; 0 when there is no seam, or
                                  when some end point is no multiple of any 1/L, L <= 65536 */
  size_t seam_segments;        /* pairs of mated maximal cut segments found on the border */
  size_t seam_segments_copied; /* of those, pairs whose pixels were made identical */
  size_t seam_pixels;          /* border pixels that received their mate's values */
  int seam_aligned;            /* 1 when every seam segment was copied and every end of one
                                  at a node of the cut (not a leaf) fell on a pixel, or there
                                  is no seam: the image is watertight along the cut */
  double seam_max_gap;         /* largest distance between mated pixels before the copy,
                                  in the mesh's units (what the copy closed) */
  size_t boundary_edges;       /* boundary edges of the uv mesh */
  size_t open_boundary_edges;  /* of those, edges with no mate: the input's own boundary */
} gf_gimage_report;

/* Resamples a mesh with uv in [0,1]^2 (formats/mesh-uv.md) into an N x N
 * geometry image: for each pixel, the uv triangle holding its uv is found
 * (the one the pixel lies deepest inside, ties to the lower face index, so
 * the result does not depend on the thread count) and the three vertices'
 * positions, less the origin (the centre of the mesh's bounding box,
 * (min + max) / 2 per axis in double), are interpolated in double, then
 * rounded to float. A pixel on an input vertex's uv (within 1e-9 pixel)
 * takes that vertex's position less the origin, rounded once. Scaling the
 * mesh by a power of two scales origin and positions exactly.
 * Normals are the input's vertex normals (or, without finite ones, area-weighted
 * face normals summed over bitwise-equal positions, so the seam's two sides
 * agree) interpolated the same way and normalized; colors likewise.
 * Seam mates are then made bitwise equal (see the top of this header).
 *
 * Fails, with a message naming the count and the first offender, on: no uv
 * (GF_ERR_INVALID), NaN/Inf positions, uv or colors, indices out of range, uv
 * outside [0,1]^2, negatively oriented (flipped) uv triangles, uv triangles
 * whose areas do not sum to 1 (overlap or gaps), pixels that no triangle
 * covers; N outside [GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE] is
 * GF_ERR_LIMIT. report may be NULL. Free *out with gf_gimage_free(). */
GF_API gf_status gf_gimage_build(const gf_mesh *mesh, const gf_gimage_options *options,
                                 gf_gimage **out, gf_gimage_report *report, gf_error *err);

/* The seam step L of a parameterized mesh (see gf_gimage_report.seam_step)
 * without resampling it: sizes N with (N-1) % L == 0 are watertight. 0 when
 * the border has no seam or the step is unknown. */
GF_API gf_status gf_gimage_seam_step(const gf_mesh *mesh, uint32_t *step, gf_error *err);

/* Colors from a texture: for each pixel, the point of `textured` (the original
 * mesh, whose uv are texture coordinates) nearest to the pixel's position is
 * found, its uv interpolated, and the texture sampled bilinearly with
 * wrapping (u right; v up, so v = 1 is the texture's first row). texture is
 * width * height linear RGB triples, row 0 first. Fills image->colors,
 * allocating it when NULL. threads: 0 for every online core. */
typedef struct gf_gimage_texture {
  uint32_t width, height;
  const float *rgb; /* 3 * width * height */
} gf_gimage_texture;

GF_API gf_status gf_gimage_apply_texture(gf_gimage *image, const gf_mesh *textured,
                                         const gf_gimage_texture *texture, int threads,
                                         gf_error *err);

/* ---- The image as a surface ---------------------------------------------- */

/* The triangle mesh of the image: N*N vertices (vertex y*N + x is pixel
 * (x, y), with its uv, normal and color) and 2*(N-1)^2 faces in the order
 * and split documented above. Its positions are in object coordinates:
 * origin + position, in double. Free with gf_mesh_free(). */
GF_API gf_status gf_gimage_to_mesh(const gf_gimage *image, gf_mesh **out, gf_error *err);

/* Topology of the image's mesh after welding pixels with bitwise-equal
 * positions: what a closed input must give is boundary_edges == 0,
 * nonmanifold_edges == 0 (watertight). Triangles whose welded corners repeat
 * (they collapse where the cut folds) are counted and left out. */
typedef struct gf_gimage_topology {
  size_t welded_vertices;      /* distinct positions */
  size_t degenerate_triangles; /* two or three corners welded together */
  size_t edges;                /* distinct undirected edges of the other triangles */
  size_t boundary_edges;       /* edges with one triangle */
  size_t nonmanifold_edges;    /* edges with more than two */
  size_t inconsistent_edges;   /* two triangles that use the edge in the same direction */
} gf_gimage_topology;

GF_API gf_status gf_gimage_topology_of(const gf_gimage *image, gf_gimage_topology *topology,
                                       gf_error *err);

/* The seam's border mates, the table a walk on the image uses to cross the
 * cut (gf/trace.h's refine, gf-view's shader). Border pixel k, 0 <= k <
 * 4 (N-1), is the k-th pixel counter-clockwise from (0, 0), the direction
 * of sigma above: k < N-1 is (k, 0) on the bottom row, then the right
 * column (N-1, k - (N-1)), the top row backwards (3(N-1) - k, N-1) and the
 * left column upwards (0, 4(N-1) - k). mate[k] (4 (N-1) entries, filled by
 * the caller's array) is the next border pixel, in ascending k and then
 * round to the smallest, whose position is bitwise the same (+0 and -0 one
 * value), and k itself when no other is: each set of copies of one cut
 * point is a cycle, so that from any copy every other one is reached. No
 * entry is -1. positions is 3 N^2 floats as in gf_gimage (any frame: only
 * bitwise equality counts). GF_ERR_ARGUMENT for N outside
 * [GF_GIMAGE_MIN_SIZE, GF_GIMAGE_MAX_SIZE] or a NULL array. */
GF_API gf_status gf_gimage_border_mates(uint32_t size, const float *positions, int32_t *mate,
                                        gf_error *err);

/* ---- Error against the source mesh ---------------------------------------- */

typedef struct gf_gimage_error_options {
  int threads; /* 0: every online core; the result does not depend on it */
  gf_progress_fn progress;
  void *progress_user;
} gf_gimage_error_options;

/* Distances between the image's surface and the mesh, found by exact
 * closest-point queries (a BVH on each side), as fractions of the mesh's
 * bounding-box diagonal. Image side: every edge midpoint of the image mesh
 * (RMS by the edge-midpoint rule, exact for a quadratic). Mesh side: the
 * vertices, and each face split into k^2 sub-triangles of about the image's
 * mean pixel spacing (k <= 32) at their centroids. */
typedef struct gf_gimage_error_report {
  double hausdorff; /* max of the two one-sided Hausdorff distances */
  double rms;       /* max of the two one-sided RMS distances */
  double psnr;      /* Gu 2002: 20 log10(peak / rms), peak = the bbox diagonal, in dB */
  double hausdorff_image_to_mesh, hausdorff_mesh_to_image;
  double rms_image_to_mesh, rms_mesh_to_image;
  double normal_error_deg;     /* area-weighted mean angle between each image triangle's
                                  normal and that of the mesh face nearest the midpoint of
                                  its quad's diagonal */
  double normal_error_max_deg; /* the largest such angle */
  double diagonal;             /* the mesh's bbox diagonal, in its units */
  size_t image_samples, mesh_samples;
} gf_gimage_error_report;

/* The largest N gf_gimage_measure_error() takes: it needs about 90 bytes a
 * pixel (1.5 GB at this size). */
#define GF_GIMAGE_MAX_MEASURED_SIZE 4097

GF_API gf_status gf_gimage_measure_error(const gf_gimage *image, const gf_mesh *mesh,
                                         const gf_gimage_error_options *options,
                                         gf_gimage_error_report *stats, gf_error *err);

/* ---- OpenEXR files (formats/gimage.md) ------------------------------------ */

/* As gf_field_compression: 0 is the format's default, then the same
 * lossless codes in the same order. */
typedef enum gf_gimage_compression {
  GF_GIMAGE_COMPRESSION_DEFAULT = 0, /* ZIP: positions compress well by 16-line blocks */
  GF_GIMAGE_COMPRESSION_NONE,
  GF_GIMAGE_COMPRESSION_RLE,
  GF_GIMAGE_COMPRESSION_ZIPS, /* zlib, 1 line a chunk */
  GF_GIMAGE_COMPRESSION_ZIP,  /* zlib, 16 lines a chunk */
  GF_GIMAGE_COMPRESSION_PIZ   /* wavelet + Huffman */
} gf_gimage_compression;

typedef struct gf_gimage_write_options {
  gf_gimage_compression compression;
  const char *software; /* gfSoftware attribute, e.g. "gf-gimage 0.1.0"; NULL: "libgf VERSION" */
  uint32_t seam_step;   /* gfSeamStep; 0: none or unknown */
  int seam_aligned;     /* gfSeamAligned: 1, or 0 (not watertight along the seam) */
} gf_gimage_write_options;

/* Writes the image as a one-part scanline EXR with FLOAT channels P.X P.Y P.Z
 * [N.X N.Y N.Z] [R G B] and the gf attributes of formats/gimage.md. Atomic
 * (gf/io.h); "-" writes to standard output. The bytes depend only on the
 * image and the options. options may be NULL. */
GF_API gf_status gf_gimage_write(const char *path, const gf_gimage *image,
                                 const gf_gimage_write_options *options, gf_error *err);

/* Reads a geometry image EXR (formats/gimage.md). Safe on untrusted input.
 * Free with gf_gimage_free(). */
GF_API gf_status gf_gimage_read(const char *path, gf_gimage **out, gf_error *err);

/* The same from memory; name is used in messages. Safe on untrusted input:
 * the data window must be square with N in [GF_GIMAGE_MIN_SIZE,
 * GF_GIMAGE_MAX_SIZE], the compression lossless, and the decoded size at
 * most what the file's size can hold at that compression's largest ratio,
 * all checked before the pixels are allocated. Positions, normals and
 * colors must be finite. HALF channels are widened to float. */
GF_API gf_status gf_gimage_read_memory(const void *data, size_t size, const char *name,
                                       gf_gimage **out, gf_error *err);

#define GF_EXR_MAX_CHANNELS 32

/* The header of any one-part OpenEXR file, as far as gf cares: enough to
 * tell a geometry image (channels P.X P.Y P.Z) from a geometry field
 * (channels U V and an int attribute gfFieldN) and to summarize either. */
typedef struct gf_exr_info {
  int width, height;                      /* of the data window */
  int tiled;                              /* 0: scanline */
  int compression;                        /* OpenEXR's compression number */
  char compression_name[16];              /* "zip", "none", "piz", ... */
  int channel_count;                      /* all channels, even beyond GF_EXR_MAX_CHANNELS */
  char channels[GF_EXR_MAX_CHANNELS][32]; /* names, in the file's (sorted) order */
  int channel_types[GF_EXR_MAX_CHANNELS]; /* 0 uint, 1 half, 2 float */
  int is_gimage;                          /* has P.X, P.Y and P.Z */
  int has_normals, has_colors;
  int gimage_version; /* gfGimageVersion, or -1 */
  int gimage_size;    /* gfSize, or -1 */
  int field_n;        /* gfFieldN, or -1 */
  int seam_step;      /* gfSeamStep, or -1 */
  int seam_aligned;   /* gfSeamAligned, or -1 */
  int has_bounds;     /* gfBoundsMin/Max present */
  /* gfBoundsMin/Max: local frame, add origin for object coordinates */
  float bounds_min[3], bounds_max[3];
  int has_origin;   /* 1: gfOrigin present (a v3d); -1: present with another type */
  double origin[3]; /* gfOrigin, or 0 */
  int has_source_hash;
  uint64_t source_hash; /* gfSourceHash */
  char software[128];   /* gfSoftware, or "" */
} gf_exr_info;

/* Parses an OpenEXR header from memory (no pixel data is decoded). Fails
 * with GF_ERR_FORMAT on what is not OpenEXR, GF_ERR_UNSUPPORTED on multi-part
 * or deep files. Safe on untrusted input. */
GF_API gf_status gf_exr_read_info(const void *data, size_t size, const char *name,
                                  gf_exr_info *info, gf_error *err);

#ifdef __cplusplus
}
#endif
#endif
