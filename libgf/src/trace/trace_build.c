/* Making a tracer (gf/trace.h): the field entries, the geometry image, and
 * the structures refine walks and traverses - the seam mates and the
 * min-max quadtree, built by the public functions a renderer uploads them
 * with (gf_gimage_border_mates, gf_tracer_tree_layout/boxes), so that the
 * CPU tracer and the shader read the same bits. */
#include <assert.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "common/endian.h"
#include "gf/pack.h"
#include "gf/trace.h"
#include "trace_internal.h"

/* ---- The quadtree (layout: gf/trace.h) ------------------------------------ */

gf_status gf_tracer_tree_layout(uint32_t N, gf_tracer_tree *tree) {
  memset(tree, 0, sizeof *tree);
  if (N < GF_GIMAGE_MIN_SIZE || N > GF_GIMAGE_MAX_SIZE)
    return GF_ERR_ARGUMENT;
  uint32_t side = N - 1;
  size_t total = 0;
  for (;;) {
    assert(tree->levels < GF_TRACER_TREE_MAX_LEVELS);
    tree->side[tree->levels] = side;
    tree->offset[tree->levels] = total;
    total += (size_t)side * side;
    tree->levels++;
    if (side == 1)
      break;
    side = (side + 1) / 2;
  }
  tree->nodes = total;
  return GF_OK;
}

void gf_tracer_tree_boxes(uint32_t N, const float *pos, const gf_tracer_tree *tree, float *boxes) {
  assert(tree->levels >= 1 && tree->side[0] == N - 1);
  for (uint32_t y = 0; y + 1 < N; y++)
    for (uint32_t x = 0; x + 1 < N; x++) {
      float *box = boxes + 6 * ((size_t)y * (N - 1) + x);
      const float *p[4] = {pos + 3 * ((size_t)y * N + x), pos + 3 * ((size_t)y * N + x + 1),
                           pos + 3 * ((size_t)(y + 1) * N + x),
                           pos + 3 * ((size_t)(y + 1) * N + x + 1)};
      for (int k = 0; k < 3; k++) {
        box[k] = fminf(fminf(p[0][k], p[1][k]), fminf(p[2][k], p[3][k]));
        box[3 + k] = fmaxf(fmaxf(p[0][k], p[1][k]), fmaxf(p[2][k], p[3][k]));
      }
    }
  for (uint32_t l = 1; l < tree->levels; l++) {
    uint32_t cs = tree->side[l - 1], ps = tree->side[l];
    const float *child = boxes + 6 * tree->offset[l - 1];
    float *parent = boxes + 6 * tree->offset[l];
    for (uint32_t y = 0; y < ps; y++)
      for (uint32_t x = 0; x < ps; x++) {
        float *box = parent + 6 * ((size_t)y * ps + x);
        for (int k = 0; k < 3; k++) {
          box[k] = INFINITY;
          box[3 + k] = -INFINITY;
        }
        for (uint32_t cy = 2 * y; cy < 2 * y + 2 && cy < cs; cy++)
          for (uint32_t cx = 2 * x; cx < 2 * x + 2 && cx < cs; cx++) {
            const float *c = child + 6 * ((size_t)cy * cs + cx);
            for (int k = 0; k < 3; k++) {
              box[k] = fminf(box[k], c[k]);
              box[3 + k] = fmaxf(box[3 + k], c[3 + k]);
            }
          }
      }
  }
}

/* ---- The tracer ------------------------------------------------------------ */

void gf_tracer_free(gf_tracer *tr) {
  if (!tr)
    return;
  free(tr->uvf);
  free(tr->uvq);
  free(tr->tiles);
  free(tr->pos);
  free(tr->nrm);
  free(tr->mate);
  free(tr->tree);
  free(tr);
}

static double dist3(const double a[3], const double b[3]) {
  double x = a[0] - b[0], y = a[1] - b[1], z = a[2] - b[2];
  return sqrt(x * x + y * y + z * z);
}

/* Everything but the field entries, the image copied in; the caller fills
 * uvf or uvq. */
static gf_status tracer_alloc(uint32_t n, const double lo[3], const double hi[3],
                              const double origin[3], const gf_gimage *g, gf_tracer **out,
                              gf_error *err) {
  *out = NULL;
  uint32_t N = g->size;
  size_t pixels = (size_t)N * N;
  gf_tracer *tr = calloc(1, sizeof *tr);
  if (!tr)
    goto nomem;
  tr->n = n;
  tr->N = N;
  tr->S = 6 * n * n;
  for (int k = 0; k < 3; k++) {
    tr->lo[k] = lo[k];
    tr->hi[k] = hi[k];
    tr->ext[k] = hi[k] - lo[k];
  }
  memcpy(tr->origin, origin, sizeof tr->origin);
  tr->box_diagonal = dist3(lo, hi);
  tr->pos = malloc(pixels * 3 * sizeof(float));
  tr->nrm = g->normals ? malloc(pixels * 3 * sizeof(float)) : NULL;
  if (!tr->pos || (g->normals && !tr->nrm))
    goto nomem;
  memcpy(tr->pos, g->positions, pixels * 3 * sizeof(float));
  if (tr->nrm)
    memcpy(tr->nrm, g->normals, pixels * 3 * sizeof(float));
  tr->bytes = sizeof *tr + pixels * 3 * sizeof(float) * (g->normals ? 2 : 1);
  *out = tr;
  return GF_OK;
nomem:
  gf_tracer_free(tr);
  return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %ux%u geometry image", N, N);
}

/* The field entries' storage: uv16 codes or floats, 2 a texel, entries
 * texels (the dense (6n^2)^2 or the sparse tiles' 64 K). */
static gf_status alloc_entries(gf_tracer *tr, int quantized, size_t entries, gf_error *err) {
  tr->has_field = 1;
  size_t bytes = entries * 2 * (quantized ? sizeof(uint16_t) : sizeof(float));
  void *p = malloc(bytes);
  if (!p)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a field of n = %u", tr->n);
  if (quantized)
    tr->uvq = p;
  else
    tr->uvf = p;
  tr->bytes += bytes;
  tr->field_bytes += bytes;
  return GF_OK;
}

/* The image's diagonal and refine's structures, once the image is in. */
static gf_status build_structures(gf_tracer *tr, gf_error *err) {
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < (size_t)tr->N * tr->N; i++)
    for (int k = 0; k < 3; k++) {
      double p = tr->pos[3 * i + k];
      if (p < lo[k])
        lo[k] = p;
      if (p > hi[k])
        hi[k] = p;
    }
  tr->diagonal = dist3(lo, hi);
  if (!(tr->diagonal > 0))
    tr->diagonal = tr->box_diagonal;
  /* The size was checked by whoever made the image: only memory fails. */
  gf_status st = gf_tracer_tree_layout(tr->N, &tr->layout);
  assert(st == GF_OK);
  uint32_t M = 4 * (tr->N - 1);
  tr->tree = malloc(tr->layout.nodes * 6 * sizeof(float));
  tr->mate = malloc(M * sizeof *tr->mate);
  if (!tr->tree || !tr->mate)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for the seams and box hierarchy");
  tr->bytes += tr->layout.nodes * 6 * sizeof(float) + M * sizeof *tr->mate;
  gf_tracer_tree_boxes(tr->N, tr->pos, &tr->layout, tr->tree);
  st = gf_gimage_border_mates(tr->N, tr->pos, tr->mate, NULL);
  assert(st == GF_OK);
  return st;
}

/* Builds refine's structures once the entries are in (st: how filling them
 * went) and hands the tracer out, or frees it: the one cleanup. */
static gf_status finish(gf_tracer *tr, gf_status st, gf_tracer **out, gf_error *err) {
  if (st == GF_OK)
    st = build_structures(tr, err);
  if (st != GF_OK) {
    gf_tracer_free(tr);
    return st;
  }
  *out = tr;
  return GF_OK;
}

gf_status gf_tracer_create(const gf_gimage *g, const gf_field *f, gf_tracer **out, gf_error *err) {
  *out = NULL;
  gf_status st = gf_pack_check(g, f, err);
  if (st)
    return st;
  double lo[3] = {f->box_min[0], f->box_min[1], f->box_min[2]};
  double hi[3] = {f->box_max[0], f->box_max[1], f->box_max[2]};
  gf_tracer *tr;
  if ((st = tracer_alloc(f->n, lo, hi, f->origin, g, &tr, err)))
    return st;
  st = alloc_entries(tr, 0, (size_t)tr->S * tr->S, err);
  /* Hits within gf_pack_check()'s 1e-5 of [0,1]^2 are clamped onto it. */
  size_t entries = (size_t)tr->S * tr->S;
  for (size_t e = 0; st == GF_OK && e < 2 * entries; e++) {
    float u = f->uv[e];
    tr->uvf[e] = u == -1.0f ? u : u < 0 ? 0 : u > 1 ? 1 : u;
  }
  return finish(tr, st, out, err);
}

gf_status gf_tracer_from_pack(const gf_pack *pack, gf_tracer **out, gf_error *err) {
  *out = NULL;
  int sparse = gf_pack_field_is_sparse(pack);
  const gf_pack_section *fs =
      gf_pack_find(pack, sparse ? GF_PACK_FIELD_TILES : GF_PACK_FIELD_UV);
  const gf_pack_section *ix = gf_pack_find(pack, GF_PACK_FIELD_INDEX);
  if (gf_pack_has_field(pack) && (!fs || !fs->data || (sparse && !ix->data)))
    return gf_error_set(err, GF_ERR_ARGUMENT, "gf_tracer_from_pack: the field was not decoded");
  gf_gimage *g;
  gf_status st = gf_pack_decode_gimage(pack, &g, err);
  if (st)
    return st;
  gf_tracer *tr;
  st = tracer_alloc(pack->n, pack->box_min, pack->box_max, pack->origin, g, &tr, err);
  gf_gimage_free(g);
  if (st)
    return st;
  if (!gf_pack_has_field(pack)) /* drawn, never looked up: no entries */
    return finish(tr, GF_OK, out, err);
  int quantized = fs->encoding == GF_PACK_UV16;
  /* Sparse: the tiles and their index as the file holds them (the reader
   * checked the index), so that lookups read exactly the dense entries. */
  size_t texels = (size_t)fs->width * fs->height;
  st = alloc_entries(tr, quantized, texels, err);
  if (st == GF_OK && sparse) {
    tr->M = ix->width;
    size_t m2 = (size_t)tr->M * tr->M;
    tr->tiles = malloc(m2 * sizeof *tr->tiles);
    if (!tr->tiles)
      st = gf_error_set(err, GF_ERR_NOMEM, "out of memory for a field index");
    for (size_t k = 0; st == GF_OK && k < m2; k++)
      tr->tiles[k] = gf_le_get32((const unsigned char *)ix->data + 4 * k);
    tr->bytes += m2 * sizeof *tr->tiles;
    tr->field_bytes += m2 * sizeof *tr->tiles;
  }
  size_t entries = st == GF_OK ? texels : 0;
  const unsigned char *d = fs->data;
  if (quantized)
    for (size_t e = 0; e < 2 * entries; e++)
      tr->uvq[e] = (uint16_t)gf_le_get16(d + 2 * e);
  else
    for (size_t e = 0; e < 2 * entries; e++) {
      uint32_t u = gf_le_get32(d + 4 * e);
      memcpy(&tr->uvf[e], &u, 4);
    }
  return finish(tr, st, out, err);
}

void gf_tracer_get_info(const gf_tracer *tr, gf_tracer_info *info) {
  memset(info, 0, sizeof *info);
  info->n = tr->n;
  info->gimage_size = tr->N;
  info->samples = tr->S;
  for (int k = 0; k < 3; k++) {
    info->box_min[k] = tr->lo[k];
    info->box_max[k] = tr->hi[k];
    info->origin[k] = tr->origin[k];
  }
  info->diagonal = tr->diagonal;
  info->has_normals = tr->nrm != NULL;
  info->quantized_field = tr->uvq != NULL;
  info->has_field = tr->has_field;
  info->sparse_field = tr->tiles != NULL;
  info->field_bytes = tr->field_bytes;
  info->bytes = tr->bytes;
}

int gf_tracer_has_field(const gf_tracer *tr) {
  return tr->has_field;
}
