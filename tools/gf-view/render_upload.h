/* tools/gf-view/render_upload.h - what gf-view uploads of an object, in the
 * .gfp's own encodings (formats/gfp.md), so that GL memory is what the file
 * stores and the shader decodes as libgf's tracer does:
 *  - positions: unorm16 codes relative to the object's box (GL_RGB16; the
 *    shader computes box_min + (box_max - box_min) q / 65535), 6 bytes a
 *    pixel;
 *  - normals: oct16 codes (GL_RG16; decoded in the shader), 4 bytes a pixel,
 *    computed from the positions for an object without a normal map;
 *  - the field: the sparse tiles and their index (formats/gfp.md 1.2, "Sparse
 *    field"), a dense table cut into them here; none for an object that no
 *    ray looks up (field_n 0);
 *  - refine's quadtree without its lowest level: the shader takes a quad's
 *    box from its four positions (the same bits the triangle test reads);
 *    the levels above as min-max boxes of the position codes (GL_RGB16, 12
 *    bytes a node, decoded as the positions are: every box holds exactly the
 *    decoded corners below it, so the walk is the float tree's).
 * The tracer of libgf reads the same codes (gf_tracer_from_pack). */
#ifndef GF_VIEW_RENDER_UPLOAD_H
#define GF_VIEW_RENDER_UPLOAD_H

#include <stddef.h>
#include <stdint.h>

#include "gf/pack.h"
#include "gf/status.h"
#include "gf/trace.h"
#include "render_gl.h"

/* The texture unit of the field's tile index (units 0 to 5 are the images,
 * the tiles, the quadtree and the seams; 6 and 7 render_gl.c's; 12 on the
 * BVH's). */
#define UNIT_FIELD_INDEX 8

/* Points v's image at the pack's 16-bit sections where it has them (little-
 * endian hosts; else the upload encodes g's floats): positions16, normals16.
 * g is the pack's decoded image (gf_pack_decode_gimage), which v->positions
 * etc. already name. */
void view_object_gimage_from_pack(view_object *v, const gf_pack *pack);

/* Sets v's field from the pack: field_n and the sparse index and tiles (or
 * the dense uv16 table) pointing into the pack's sections, or, where the
 * bytes cannot be used as they are, a float decode into *owned (free with
 * gf_free()). A pack without a field leaves field_n 0. */
gf_status view_object_field_from_pack(view_object *v, const gf_pack *pack, float **owned,
                                      gf_error *err);

/* One object's arrays as they go to the GL (all malloc'd here). */
typedef struct upload_object {
  uint16_t *pos16;      /* 3 N^2 */
  uint16_t *nrm16;      /* 2 N^2 */
  uint32_t *index;      /* M x M, or NULL without a field */
  uint32_t side;        /* M */
  uint32_t tiles;       /* K stored tiles */
  uint16_t *tiles16;    /* 2 x 64 K, when the field is uv16 */
  float *tilesf;        /* 2 x 64 K, when float32 */
  uint16_t *tree;       /* 6 position codes (min, max) a node of levels >= 1, or NULL */
  size_t tree_nodes;    /* nodes of levels >= 1 */
  int32_t *mate;        /* 4 (N - 1), or NULL without a field */
  gf_tracer_tree layout; /* the quadtree's (gf/trace.h) */
} upload_object;

/* Encodes (or copies) what the GL takes of o. The positions are quantized
 * against o's box exactly as gf-pack does when o has no 16-bit codes. */
gf_status upload_prepare(const view_object *o, upload_object *u, gf_error *err);
void upload_release(upload_object *u);

#endif
