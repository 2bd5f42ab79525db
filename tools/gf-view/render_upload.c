/* What gf-view uploads of an object (render_upload.h): the .gfp's 16-bit
 * image codes, the sparse field, the quadtree above its lowest level. */
#include "render_upload.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "gf/gimage.h"
#include "gf/trace.h"

static int little_endian(void) {
  const uint16_t one = 1;
  unsigned char b;
  memcpy(&b, &one, 1);
  return b == 1;
}

void view_object_gimage_from_pack(view_object *v, const gf_pack *pack) {
  v->positions16 = NULL;
  v->normals16 = NULL;
  if (!little_endian())
    return;
  const gf_pack_section *ps = gf_pack_find(pack, GF_PACK_POSITIONS);
  const gf_pack_section *ns = gf_pack_find(pack, GF_PACK_NORMALS);
  if (ps && ps->data && ps->encoding == GF_PACK_UNORM16)
    v->positions16 = ps->data;
  if (ns && ns->data && ns->encoding == GF_PACK_OCT16)
    v->normals16 = ns->data;
}

gf_status view_object_field_from_pack(view_object *v, const gf_pack *pack, float **owned,
                                      gf_error *err) {
  *owned = NULL;
  v->field_n = 0;
  v->field_uv = NULL;
  v->field_uv16 = NULL;
  v->field_index = NULL;
  v->field_tiles16 = NULL;
  v->field_tilesf = NULL;
  v->field_tile_count = 0;
  if (!gf_pack_has_field(pack))
    return GF_OK;
  v->field_n = pack->n;
  if (gf_pack_field_is_sparse(pack) && little_endian()) {
    /* The sections' payloads are the textures (the reader checked the index). */
    const gf_pack_section *ix = gf_pack_find(pack, GF_PACK_FIELD_INDEX);
    const gf_pack_section *ts = gf_pack_find(pack, GF_PACK_FIELD_TILES);
    v->field_index = ix->data;
    v->field_tile_count = ts->height;
    if (ts->encoding == GF_PACK_UV16)
      v->field_tiles16 = ts->data;
    else
      v->field_tilesf = ts->data;
    return GF_OK;
  }
  const gf_pack_section *fs = gf_pack_find(pack, GF_PACK_FIELD_UV);
  if (fs && fs->encoding == GF_PACK_UV16 && little_endian()) {
    v->field_uv16 = fs->data;
    v->field_miss16 = 65535;
    return GF_OK;
  }
  gf_status st = gf_pack_decode_field(pack, owned, err);
  if (st)
    return st;
  v->field_uv = *owned;
  return GF_OK;
}

/* ---- Encodings (formats/gfp.md) ------------------------------------------------ */

static uint16_t unorm16(double x) {
  if (!(x > 0))
    return 0;
  if (x >= 1)
    return 65535;
  return (uint16_t)lrint(x * 65535.0);
}

static double sign_not_zero(double x) {
  return x < 0 ? -1.0 : 1.0;
}

/* The octahedral map, rounded to the nearest code. */
static void oct_encode(const float n[3], uint16_t q[2]) {
  double x = n[0], y = n[1], z = n[2];
  double s = fabs(x) + fabs(y) + fabs(z);
  double e[2] = {0, 0};
  if (s > 0) {
    x /= s, y /= s;
    if (z < 0) {
      double ox = (1 - fabs(y)) * sign_not_zero(x), oy = (1 - fabs(x)) * sign_not_zero(y);
      x = ox, y = oy;
    }
    e[0] = x, e[1] = y;
  }
  for (int k = 0; k < 2; k++)
    q[k] = unorm16(e[k] * 0.5 + 0.5);
}

/* Vertex normals of the geometry-image mesh, for objects stored without a
 * normal map: the sum of the adjacent triangles' area-weighted normals. */
static float *normals_from_positions(uint32_t n, const float *p) {
  float *nr = calloc((size_t)3 * n * n, sizeof *nr);
  if (!nr)
    return NULL;
  for (uint32_t y = 0; y + 1 < n; y++)
    for (uint32_t x = 0; x + 1 < n; x++) {
      uint32_t q[4] = {y * n + x, y * n + x + 1, (y + 1) * n + x + 1, (y + 1) * n + x};
      uint32_t tri[2][3] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}};
      for (int t = 0; t < 2; t++) {
        const float *a = p + 3 * tri[t][0], *b = p + 3 * tri[t][1], *c = p + 3 * tri[t][2];
        float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        float e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        float fn[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                       e1[0] * e2[1] - e1[1] * e2[0]};
        for (int k = 0; k < 3; k++)
          for (int i = 0; i < 3; i++)
            nr[3 * tri[t][k] + i] += fn[i];
      }
    }
  for (size_t i = 0; i < (size_t)n * n; i++) {
    float *v = nr + 3 * i;
    float l = sqrtf(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (l > 0)
      v[0] /= l, v[1] /= l, v[2] /= l;
  }
  return nr;
}

/* ---- The field as tiles ---------------------------------------------------------- */

/* A dense table cut into the sparse layout (formats/gfp.md 1.2). */
static gf_status tile_dense(const view_object *o, upload_object *u, gf_error *err) {
  const uint32_t T = GF_PACK_TILE, S = 6 * o->field_n * o->field_n, M = (S + T - 1) / T;
  u->side = M;
  u->index = calloc((size_t)M * M, sizeof *u->index);
  if (!u->index)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  uint32_t K = 0;
  for (uint32_t a = 0; a < M; a++)
    for (uint32_t b = 0; b < M; b++) {
      int hit = 0;
      for (uint32_t i = a * T; i < a * T + T && i < S && !hit; i++)
        for (uint32_t j = b * T; j < b * T + T && j < S && !hit; j++) {
          size_t e = (size_t)i * S + j;
          hit = o->field_uv16 ? o->field_uv16[2 * e] != o->field_miss16 : o->field_uv[2 * e] >= 0;
        }
      u->index[(size_t)a * M + b] = hit ? ++K : 0;
    }
  u->tiles = K;
  size_t texels = (size_t)K * T * T;
  if (o->field_uv16)
    u->tiles16 = malloc((texels ? texels : 1) * 2 * sizeof *u->tiles16);
  else
    u->tilesf = malloc((texels ? texels : 1) * 2 * sizeof *u->tilesf);
  if (!u->tiles16 && !u->tilesf)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  for (uint32_t a = 0; a < M; a++)
    for (uint32_t b = 0; b < M; b++) {
      uint32_t k = u->index[(size_t)a * M + b];
      for (uint32_t r = 0; k && r < T; r++)
        for (uint32_t c = 0; c < T; c++) {
          size_t t = ((size_t)(k - 1) * T * T + r * T + c) * 2;
          uint32_t i = a * T + r, j = b * T + c;
          int in = i < S && j < S;
          size_t e = ((size_t)i * S + j) * 2;
          if (u->tiles16) {
            /* the .gfp's miss code, whatever the object's own */
            int miss = !in || o->field_uv16[e] == o->field_miss16;
            u->tiles16[t] = miss ? 65535 : o->field_uv16[e];
            u->tiles16[t + 1] = miss ? 65535 : o->field_uv16[e + 1];
          } else {
            u->tilesf[t] = in ? o->field_uv[e] : -1.0f;
            u->tilesf[t + 1] = in ? o->field_uv[e + 1] : -1.0f;
          }
        }
    }
  return GF_OK;
}

static gf_status copy_sparse(const view_object *o, upload_object *u, gf_error *err) {
  const uint32_t S = 6 * o->field_n * o->field_n, M = (S + GF_PACK_TILE - 1) / GF_PACK_TILE;
  size_t texels = (size_t)o->field_tile_count * GF_PACK_TILE * GF_PACK_TILE;
  u->side = M;
  u->tiles = o->field_tile_count;
  u->index = malloc((size_t)M * M * sizeof *u->index);
  if (o->field_tiles16)
    u->tiles16 = malloc((texels ? texels : 1) * 2 * sizeof *u->tiles16);
  else
    u->tilesf = malloc((texels ? texels : 1) * 2 * sizeof *u->tilesf);
  if (!u->index || (!u->tiles16 && !u->tilesf))
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory");
  memcpy(u->index, o->field_index, (size_t)M * M * sizeof *u->index);
  if (u->tiles16)
    memcpy(u->tiles16, o->field_tiles16, texels * 2 * sizeof *u->tiles16);
  else
    memcpy(u->tilesf, o->field_tilesf, texels * 2 * sizeof *u->tilesf);
  return GF_OK;
}

/* ---- One object ---------------------------------------------------------------- */

void upload_release(upload_object *u) {
  free(u->pos16);
  free(u->nrm16);
  free(u->index);
  free(u->tiles16);
  free(u->tilesf);
  free(u->tree);
  free(u->mate);
  memset(u, 0, sizeof *u);
}

gf_status upload_prepare(const view_object *o, upload_object *u, gf_error *err) {
  memset(u, 0, sizeof *u);
  const uint32_t N = o->gimage_n;
  const size_t pix = (size_t)N * N;
  u->pos16 = malloc(pix * 3 * sizeof *u->pos16);
  u->nrm16 = malloc(pix * 2 * sizeof *u->nrm16);
  if (!u->pos16 || !u->nrm16)
    goto nomem;
  if (o->positions16) {
    memcpy(u->pos16, o->positions16, pix * 3 * sizeof *u->pos16);
  } else {
    for (size_t i = 0; i < pix; i++)
      for (int k = 0; k < 3; k++)
        u->pos16[3 * i + k] =
            unorm16((o->positions[3 * i + k] - o->box_min[k]) / (o->box_max[k] - o->box_min[k]));
  }
  if (o->normals16) {
    memcpy(u->nrm16, o->normals16, pix * 2 * sizeof *u->nrm16);
  } else {
    float *computed = NULL;
    if (!o->normals && !(computed = normals_from_positions(N, o->positions)))
      goto nomem;
    const float *nr = o->normals ? o->normals : computed;
    for (size_t i = 0; i < pix; i++)
      oct_encode(nr + 3 * i, u->nrm16 + 2 * i);
    free(computed);
  }
  if (gf_tracer_tree_layout(N, &u->layout) != GF_OK) {
    upload_release(u);
    return gf_error_set(err, GF_ERR_LIMIT, "a %ux%u geometry image is too large for the GL", N, N);
  }
  if (o->field_n == 0)
    return GF_OK; /* drawn, never looked up: no field, no quadtree, no seams */
  gf_status st = o->field_index ? copy_sparse(o, u, err) : tile_dense(o, u, err);
  if (st) {
    upload_release(u);
    return st;
  }
  /* The quadtree from level 1 up (the shader boxes a quad from its corners),
   * built over the position codes themselves (integers, exact in floats):
   * min-max codes decode monotonically, so each box holds the decoded
   * corners under it, bit for bit what the shader's level 0 reads. */
  float *codes = malloc(pix * 3 * sizeof *codes);
  float *all = malloc(u->layout.nodes * 6 * sizeof *all);
  u->mate = malloc(4 * ((size_t)N - 1) * sizeof *u->mate);
  if (!codes || !all || !u->mate) {
    free(codes);
    free(all);
    goto nomem;
  }
  for (size_t i = 0; i < 3 * pix; i++)
    codes[i] = (float)u->pos16[i];
  gf_tracer_tree_boxes(N, codes, &u->layout, all);
  free(codes);
  size_t first = u->layout.levels > 1 ? u->layout.offset[1] : u->layout.nodes;
  u->tree_nodes = u->layout.nodes - first;
  u->tree = malloc((u->tree_nodes ? u->tree_nodes : 1) * 6 * sizeof *u->tree);
  if (!u->tree) {
    free(all);
    goto nomem;
  }
  for (size_t i = 0; i < u->tree_nodes * 6; i++)
    u->tree[i] = (uint16_t)all[6 * first + i];
  free(all);
  /* The seam's mates, as libgf's tracer links them. */
  st = gf_gimage_border_mates(N, o->positions, u->mate, err);
  if (st)
    upload_release(u);
  return st;
nomem:
  upload_release(u);
  return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %ux%u geometry image's upload", N,
                      N);
}
