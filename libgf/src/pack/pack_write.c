/* Writing .gfp files (formats/gfp.md): encode each section for the GPU,
 * measure what the encoding loses, compress with zstd, lay out and checksum.
 *
 * Determinism: zstd's multithreaded mode cuts the input into jobs whose size
 * depends on the level and the window, not on the number of workers, so for
 * any nbWorkers >= 1 the frame is the same (tested in test_pack.c). The
 * single-threaded mode (nbWorkers = 0) makes different bytes, so it is never
 * used: one thread means one worker. */
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zstd.h>
#include <zstd_errors.h>

#include "gf/io.h"
#include "gf/pack.h"
#include "gf/parallel.h"
#include "pack_internal.h"

typedef struct section_out {
  uint32_t kind, encoding, components, component_bytes, width, height;
  unsigned char *raw;
  size_t raw_size;
  unsigned char *stored; /* == raw when not compressed */
  size_t stored_size;
  uint32_t compression;
} section_out;

static int host_is_little_endian(void) {
  const uint16_t one = 1;
  unsigned char b;
  memcpy(&b, &one, 1);
  return b == 1;
}

/* Floats to little-endian bytes. */
static void put_floats(unsigned char *dst, const float *src, size_t count) {
  if (host_is_little_endian()) {
    memcpy(dst, src, count * 4);
    return;
  }
  for (size_t i = 0; i < count; i++) {
    uint32_t u;
    memcpy(&u, &src[i], 4);
    gf_le_put32(dst + 4 * i, u);
  }
}

static void put_u16s(unsigned char *dst, const uint16_t *src, size_t count) {
  for (size_t i = 0; i < count; i++)
    gf_le_put16(dst + 2 * i, src[i]);
}

static double dist3(const double a[3], const double b[3]) {
  return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
              (a[2] - b[2]) * (a[2] - b[2]));
}

static gf_status alloc_raw(section_out *s, uint32_t kind, uint32_t encoding, uint32_t components,
                           uint32_t component_bytes, uint32_t width, uint32_t height,
                           gf_error *err) {
  s->kind = kind;
  s->encoding = encoding;
  s->components = components;
  s->component_bytes = component_bytes;
  s->width = width;
  s->height = height;
  s->raw_size = (size_t)width * height * components * component_bytes;
  s->raw = malloc(s->raw_size ? s->raw_size : 1);
  if (!s->raw)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %zu-byte %s section", s->raw_size,
                        gf_pack_kind_name(kind));
  return GF_OK;
}

/* The longest edge of any image triangle (quad sides and p00-p11
 * diagonals): moving the uv by (du, dv) moves the surface point by at most
 * (|du| + |dv|) (N - 1) times this. */
static double longest_edge(const gf_gimage *g) {
  uint32_t N = g->size;
  double m = 0;
  for (uint32_t y = 0; y + 1 < N; y++)
    for (uint32_t x = 0; x + 1 < N; x++) {
      const float *p00 = g->positions + 3 * ((size_t)y * N + x);
      const float *p10 = p00 + 3, *p01 = p00 + 3 * (size_t)N, *p11 = p01 + 3;
      const float *pairs[4][2] = {{p00, p10}, {p00, p01}, {p00, p11}, {p10, p11}};
      for (int e = 0; e < 4; e++) {
        double a[3] = {pairs[e][0][0], pairs[e][0][1], pairs[e][0][2]};
        double b[3] = {pairs[e][1][0], pairs[e][1][1], pairs[e][1][2]};
        double d = dist3(a, b);
        if (d > m)
          m = d;
      }
      if (x + 2 == N) {
        double a[3] = {p10[0], p10[1], p10[2]}, b[3] = {p11[0], p11[1], p11[2]};
        double d = dist3(a, b);
        if (d > m)
          m = d;
      }
      if (y + 2 == N) {
        double a[3] = {p01[0], p01[1], p01[2]}, b[3] = {p11[0], p11[1], p11[2]};
        double d = dist3(a, b);
        if (d > m)
          m = d;
      }
    }
  return m;
}

static double image_diagonal(const gf_gimage *g) {
  uint32_t N = g->size;
  double lo[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, hi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
  for (size_t i = 0; i < (size_t)N * N; i++)
    for (int k = 0; k < 3; k++) {
      double p = g->positions[3 * i + k];
      if (p < lo[k])
        lo[k] = p;
      if (p > hi[k])
        hi[k] = p;
    }
  double d = dist3(lo, hi);
  return d > 0 ? d : 1;
}

static gf_status encode_field(const gf_gimage *g, const gf_field *f, int lossless, section_out *s,
                              gf_pack_report *r, gf_error *err) {
  uint32_t S = 6 * f->n * f->n;
  size_t entries = (size_t)S * S;
  gf_status st = alloc_raw(s, GF_PACK_FIELD_UV, lossless ? GF_PACK_FLOAT32 : GF_PACK_UV16, 2,
                           lossless ? 4 : 2, S, S, err);
  if (st)
    return st;
  size_t hits = 0;
  double uv_err = 0, pos_err = 0;
  uint32_t N = g->size;
  for (size_t e = 0; e < entries; e++) {
    float u = f->uv[2 * e], v = f->uv[2 * e + 1];
    int hit = !(u == -1.0f && v == -1.0f);
    hits += hit;
    if (lossless) {
      /* The spec's [0,1]: only values a hair outside change. */
      float c[2] = {u, v};
      for (int k = 0; hit && k < 2; k++)
        c[k] = c[k] < 0 ? 0 : c[k] > 1 ? 1 : c[k];
      put_floats(s->raw + 8 * e, c, 2);
      continue;
    }
    uint16_t q[2];
    gfq_uv_encode(hit ? u : -1.0f, hit ? v : -1.0f, q);
    put_u16s(s->raw + 4 * e, q, 2);
    if (!hit)
      continue;
    float du, dv;
    gf_pack_uv16_decode(q, &du, &dv);
    double eu = fabs((double)du - u), ev = fabs((double)dv - v);
    if (eu > uv_err)
      uv_err = eu;
    if (ev > uv_err)
      uv_err = ev;
    double a[3], b[3];
    gf_surface_eval(g->positions, N, u, v, a);
    gf_surface_eval(g->positions, N, du, dv, b);
    double d = dist3(a, b);
    if (d > pos_err)
      pos_err = d;
  }
  r->field_hits = hits;
  r->uv_error = uv_err;
  r->uv_position_error = pos_err;
  return GF_OK;
}

/* The sparse layout (formats/gfp.md 1.2) of a dense field section: the
 * M x M index and the stored 8 x 8 tiles, all-miss tiles left out. dense
 * keeps its raw bytes (freed by the caller). */
static int texel_is_miss(const unsigned char *t, uint32_t encoding) {
  if (encoding == GF_PACK_UV16)
    return gf_le_get16(t) == GFP_UV16_MISS;
  uint32_t u = gf_le_get32(t);
  float f;
  memcpy(&f, &u, 4);
  return f == -1.0f;
}

static gf_status tile_field(const section_out *dense, section_out *index, section_out *tiles,
                            gf_pack_report *r, gf_error *err) {
  const uint32_t T = GF_PACK_TILE, S = dense->width, M = (S + T - 1) / T;
  const size_t tb = (size_t)dense->components * dense->component_bytes; /* bytes a texel */
  gf_status st = alloc_raw(index, GF_PACK_FIELD_INDEX, GF_PACK_UINT32, 1, 4, M, M, err);
  if (st)
    return st;
  uint32_t K = 0;
  for (uint32_t a = 0; a < M; a++)
    for (uint32_t b = 0; b < M; b++) {
      int any = 0;
      for (uint32_t i = a * T; i < a * T + T && i < S && !any; i++)
        for (uint32_t j = b * T; j < b * T + T && j < S && !any; j++)
          any = !texel_is_miss(dense->raw + ((size_t)i * S + j) * tb, dense->encoding);
      gf_le_put32(index->raw + 4 * ((size_t)a * M + b), any ? ++K : 0);
    }
  st = alloc_raw(tiles, GF_PACK_FIELD_TILES, dense->encoding, dense->components,
                 dense->component_bytes, T * T, K, err);
  if (st)
    return st;
  /* A miss texel, for the positions past the table's edge. */
  unsigned char miss[8];
  if (dense->encoding == GF_PACK_UV16) {
    gf_le_put16(miss, GFP_UV16_MISS);
    gf_le_put16(miss + 2, GFP_UV16_MISS);
  } else {
    const float m[2] = {-1.0f, -1.0f};
    put_floats(miss, m, 2);
  }
  for (uint32_t a = 0; a < M; a++)
    for (uint32_t b = 0; b < M; b++) {
      uint32_t k = gf_le_get32(index->raw + 4 * ((size_t)a * M + b));
      if (!k)
        continue;
      unsigned char *row = tiles->raw + (size_t)(k - 1) * T * T * tb;
      for (uint32_t rr = 0; rr < T; rr++)
        for (uint32_t c = 0; c < T; c++) {
          uint32_t i = a * T + rr, j = b * T + c;
          memcpy(row + ((size_t)rr * T + c) * tb,
                 i < S && j < S ? dense->raw + ((size_t)i * S + j) * tb : miss, tb);
        }
    }
  r->tiles = (size_t)M * M;
  r->tiles_stored = K;
  return GF_OK;
}

static gf_status encode_positions(const gf_gimage *g, const double lo[3], const double hi[3],
                                  int lossless, section_out *s, gf_pack_report *r, gf_error *err) {
  uint32_t N = g->size;
  size_t pixels = (size_t)N * N;
  gf_status st = alloc_raw(s, GF_PACK_POSITIONS, lossless ? GF_PACK_FLOAT32 : GF_PACK_UNORM16, 3,
                           lossless ? 4 : 2, N, N, err);
  if (st)
    return st;
  if (lossless) {
    put_floats(s->raw, g->positions, 3 * pixels);
    return GF_OK;
  }
  double worst = 0;
  for (size_t i = 0; i < pixels; i++) {
    uint16_t q[3];
    float p[3];
    gfq_position_encode(g->positions + 3 * i, lo, hi, q);
    put_u16s(s->raw + 6 * i, q, 3);
    gfq_position_decode(q, lo, hi, p);
    double a[3] = {g->positions[3 * i], g->positions[3 * i + 1], g->positions[3 * i + 2]};
    double b[3] = {p[0], p[1], p[2]};
    double d = dist3(a, b);
    if (d > worst)
      worst = d;
  }
  r->position_error = worst;
  return GF_OK;
}

static gf_status encode_normals(const gf_gimage *g, int lossless, section_out *s, gf_pack_report *r,
                                gf_error *err) {
  uint32_t N = g->size;
  size_t pixels = (size_t)N * N;
  gf_status st = alloc_raw(s, GF_PACK_NORMALS, lossless ? GF_PACK_FLOAT32 : GF_PACK_OCT16,
                           lossless ? 3 : 2, lossless ? 4 : 2, N, N, err);
  if (st)
    return st;
  if (lossless) {
    put_floats(s->raw, g->normals, 3 * pixels);
    return GF_OK;
  }
  double worst = 0;
  for (size_t i = 0; i < pixels; i++) {
    const float *n = g->normals + 3 * i;
    uint16_t q[2];
    float d[3];
    gfq_oct_encode(n, q);
    put_u16s(s->raw + 4 * i, q, 2);
    gfq_oct_decode(q, d);
    double len = sqrt((double)n[0] * n[0] + (double)n[1] * n[1] + (double)n[2] * n[2]);
    if (!(len > 0))
      continue; /* a zero normal has no direction to lose */
    double c = (d[0] * (double)n[0] + d[1] * (double)n[1] + d[2] * (double)n[2]) / len;
    double cross[3] = {d[1] * (double)n[2] - d[2] * (double)n[1],
                       d[2] * (double)n[0] - d[0] * (double)n[2],
                       d[0] * (double)n[1] - d[1] * (double)n[0]};
    double sn = sqrt(cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]) / len;
    double a = atan2(sn, c) * (180.0 / 3.14159265358979323846);
    if (a > worst)
      worst = a;
  }
  r->normal_error_deg = worst;
  return GF_OK;
}

static gf_status encode_colors(const gf_gimage *g, int lossless, section_out *s, gf_pack_report *r,
                               gf_error *err) {
  uint32_t N = g->size;
  size_t count = (size_t)N * N * 3;
  int in_unit = 1;
  for (size_t i = 0; i < count && in_unit; i++)
    in_unit = g->colors[i] >= 0 && g->colors[i] <= 1;
  int f32 = lossless || !in_unit;
  gf_status st = alloc_raw(s, GF_PACK_COLORS, f32 ? GF_PACK_FLOAT32 : GF_PACK_UNORM16, 3,
                           f32 ? 4 : 2, N, N, err);
  if (st)
    return st;
  if (f32) {
    put_floats(s->raw, g->colors, count);
    return GF_OK;
  }
  double worst = 0;
  for (size_t i = 0; i < count; i++) {
    uint16_t q = gfq_unorm16(g->colors[i]);
    gf_le_put16(s->raw + 2 * i, q);
    double d = fabs((float)(q / 65535.0) - (double)g->colors[i]);
    if (d > worst)
      worst = d;
  }
  r->color_error = worst;
  return GF_OK;
}

static gf_status compress_section(section_out *s, int level, int threads, gf_error *err) {
  s->stored = s->raw;
  s->stored_size = s->raw_size;
  s->compression = GF_PACK_STORED;
  if (level < 0 || s->raw_size == 0)
    return GF_OK;
  size_t cap = ZSTD_compressBound(s->raw_size);
  unsigned char *buf = malloc(cap);
  if (!buf)
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for compression");
  ZSTD_CCtx *cctx = ZSTD_createCCtx();
  if (!cctx) {
    free(buf);
    return gf_error_set(err, GF_ERR_NOMEM, "out of memory for a zstd context");
  }
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, level);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 1);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 1);
  /* Workers >= 1 always (see the top of this file); a zstd built without
   * threads refuses the parameter and compresses the same single-job way
   * for every thread count. */
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_nbWorkers, threads);
  size_t n = ZSTD_compress2(cctx, buf, cap, s->raw, s->raw_size);
  ZSTD_freeCCtx(cctx);
  if (ZSTD_isError(n)) {
    free(buf);
    if (ZSTD_getErrorCode(n) == ZSTD_error_memory_allocation)
      return gf_error_set(err, GF_ERR_NOMEM, "out of memory compressing a section with zstd");
    return gf_error_set(err, GF_ERR_INTERNAL, "zstd compression failed: %s", ZSTD_getErrorName(n));
  }
  if (n >= s->raw_size) { /* incompressible: store it */
    free(buf);
    return GF_OK;
  }
  s->stored = buf;
  s->stored_size = n;
  s->compression = GF_PACK_ZSTD;
  return GF_OK;
}

static size_t align_up(size_t x) {
  return (x + GFP_ALIGN - 1) / GFP_ALIGN * GFP_ALIGN;
}

gf_status gf_pack_build(const gf_gimage *gimage, const gf_field *field,
                        const gf_pack_options *options, void **data, size_t *size,
                        gf_pack_report *report, gf_error *err) {
  *data = NULL;
  *size = 0;
  gf_pack_options opt = {0};
  if (options)
    opt = *options;
  gf_pack_report rep;
  memset(&rep, 0, sizeof rep);
  gf_status st = field ? gf_pack_check(gimage, field, err) : gf_pack_check_gimage(gimage, err);
  if (st)
    return st;
  double box_lo[3], box_hi[3];
  float fbox_lo[3], fbox_hi[3];
  if (field) {
    memcpy(fbox_lo, field->box_min, sizeof fbox_lo);
    memcpy(fbox_hi, field->box_max, sizeof fbox_hi);
  } else if ((st = gf_field_box(gimage, fbox_lo, fbox_hi, err))) {
    return st; /* no field: the box a field would have (formats/gfp.md 1.2) */
  }
  for (int k = 0; k < 3; k++) {
    box_lo[k] = fbox_lo[k];
    box_hi[k] = fbox_hi[k];
  }
  int level = opt.level == 0 ? 3 : opt.level;
  if (level > 19)
    level = 19;
  int threads = (int)gf_parallel_workers(opt.threads);
  if (threads > 64)
    threads = 64;

  enum { MAX_OUT = 6 };
  section_out sec[MAX_OUT], dense_field;
  memset(&dense_field, 0, sizeof dense_field);
  memset(sec, 0, sizeof sec);
  int count = 0;
  double frac_done = 0;
#define PROGRESS(f)                                                                                \
  do {                                                                                             \
    frac_done = (f);                                                                               \
    if (opt.progress)                                                                              \
      opt.progress(opt.progress_user, frac_done);                                                  \
  } while (0)
  PROGRESS(0);
  if (field && opt.dense)
    st = encode_field(gimage, field, opt.lossless, &sec[count++], &rep, err);
  else if (field)
    st = encode_field(gimage, field, opt.lossless, &dense_field, &rep, err);
  if (!st)
    st = encode_positions(gimage, box_lo, box_hi, opt.lossless, &sec[count++], &rep, err);
  if (!st && gimage->normals && !(opt.omit & GF_MESH_NORMAL))
    st = encode_normals(gimage, opt.lossless, &sec[count++], &rep, err);
  if (!st && gimage->colors && !(opt.omit & GF_MESH_COLOR))
    st = encode_colors(gimage, opt.lossless, &sec[count++], &rep, err);
  if (!st && (gimage->origin[0] != 0 || gimage->origin[1] != 0 || gimage->origin[2] != 0)) {
    /* The origin (1.1): 24 bytes, stored as they are. Without one the
     * frame is the object's, as in 1.0. */
    section_out *o = &sec[count++];
    st = alloc_raw(o, GF_PACK_ORIGIN, GF_PACK_FLOAT64, 3, 8, 1, 1, err);
    if (!st) {
      for (int k = 0; k < 3; k++)
        gf_le_putf64(o->raw + 8 * k, gimage->origin[k]);
      o->stored = o->raw;
      o->stored_size = o->raw_size;
      o->compression = GF_PACK_STORED;
    }
  }
  if (!st && field && !opt.dense) {
    /* The sparse field (1.2) last: kinds 6 and 7. */
    st = tile_field(&dense_field, &sec[count], &sec[count + 1], &rep, err);
    count += 2;
  }
  free(dense_field.raw);
  PROGRESS(0.3);
  for (int i = 0; i < count && !st; i++) {
    if (sec[i].kind == GF_PACK_ORIGIN)
      continue;
    st = compress_section(&sec[i], level, threads, err);
    PROGRESS(0.3 + 0.6 * (i + 1) / count);
  }

  unsigned char *out = NULL;
  size_t total = 0;
  if (!st) {
    size_t table_end = GF_PACK_HEADER_SIZE + (size_t)count * GF_PACK_SECTION_ENTRY_SIZE;
    size_t offsets[MAX_OUT];
    total = align_up(table_end);
    for (int i = 0; i < count; i++) {
      offsets[i] = total;
      total = i + 1 < count ? align_up(total + sec[i].stored_size) : total + sec[i].stored_size;
    }
    out = calloc(1, total);
    if (!out)
      st = gf_error_set(err, GF_ERR_NOMEM, "out of memory for a %zu-byte .gfp", total);
    if (!st) {
      unsigned char *h = out;
      memcpy(h, "GFPK", 4);
      gf_le_put16(h + 4, GF_PACK_VERSION_MAJOR);
      gf_le_put16(h + 6, GF_PACK_VERSION_MINOR);
      gf_le_put32(h + 8, GF_PACK_HEADER_SIZE);
      gf_le_put32(h + 12, (uint32_t)count);
      gf_le_put32(h + 16, GF_PACK_SECTION_ENTRY_SIZE);
      gf_le_put32(h + 20, 0); /* flags */
      gf_le_put32(h + 24, field ? field->n : 0);
      gf_le_put32(h + 28, gimage->size);
      double lo[3] = {DBL_MAX, DBL_MAX, DBL_MAX}, hi[3] = {-DBL_MAX, -DBL_MAX, -DBL_MAX};
      size_t pixels = (size_t)gimage->size * gimage->size;
      for (size_t i = 0; i < pixels; i++)
        for (int k = 0; k < 3; k++) {
          double p = gimage->positions[3 * i + k];
          if (p < lo[k])
            lo[k] = p;
          if (p > hi[k])
            hi[k] = p;
        }
      for (int k = 0; k < 3; k++) {
        gf_le_putf64(h + 32 + 8 * k, box_lo[k]);
        gf_le_putf64(h + 56 + 8 * k, box_hi[k]);
        gf_le_putf64(h + 80 + 8 * k, lo[k]);
        gf_le_putf64(h + 104 + 8 * k, hi[k]);
      }
      gf_le_put64(h + 128, gimage->source_hash);
      gf_le_put64(h + 136, total);
      /* 144..155 reserved, zero */
      for (int i = 0; i < count; i++) {
        unsigned char *e = out + GF_PACK_HEADER_SIZE + (size_t)i * GF_PACK_SECTION_ENTRY_SIZE;
        gf_le_put32(e + 0, sec[i].kind);
        gf_le_put32(e + 4, sec[i].encoding);
        gf_le_put32(e + 8, sec[i].compression);
        gf_le_put32(e + 12, sec[i].width);
        gf_le_put32(e + 16, sec[i].height);
        gf_le_put32(e + 20, sec[i].components);
        gf_le_put32(e + 24, sec[i].component_bytes);
        gf_le_put32(e + 28, 0);
        gf_le_put64(e + 32, offsets[i]);
        gf_le_put64(e + 40, sec[i].stored_size);
        gf_le_put64(e + 48, sec[i].raw_size);
        gf_le_put32(e + 56, gf_crc32c(0, sec[i].stored, sec[i].stored_size));
        gf_le_put32(e + 60, sec[i].stored == sec[i].raw ? gf_le_get32(e + 56)
                                                      : gf_crc32c(0, sec[i].raw, sec[i].raw_size));
        memcpy(out + offsets[i], sec[i].stored, sec[i].stored_size);
      }
      uint32_t crc = gf_crc32c(0, out, 156);
      crc = gf_crc32c(crc, out + GF_PACK_HEADER_SIZE, (size_t)count * GF_PACK_SECTION_ENTRY_SIZE);
      gf_le_put32(h + 156, crc);

      double diag = image_diagonal(gimage);
      double box_diag = dist3(box_lo, box_hi);
      rep.uv_position_error /= diag;
      rep.position_error /= diag;
      if (!opt.lossless) {
        /* Half a code step of uv plus the float rounding of the decoded uv,
         * through the steepest triangle; half a code step of each box side. */
        double duv = 0.5 / GFP_UV16_SCALE + 1.2e-7;
        rep.uv_position_bound = 2 * duv * (gimage->size - 1) * longest_edge(gimage) / diag;
        rep.position_bound = (0.5 / 65535.0 * box_diag + 6e-8 * box_diag) / diag;
      }
      rep.bytes = total;
      rep.section_count = (uint32_t)count;
      for (int i = 0; i < count; i++) {
        rep.sections[i].kind = sec[i].kind;
        rep.sections[i].encoding = sec[i].encoding;
        rep.sections[i].compression = sec[i].compression;
        rep.sections[i].stored_size = sec[i].stored_size;
        rep.sections[i].raw_size = sec[i].raw_size;
      }
    }
  }
  for (int i = 0; i < MAX_OUT; i++) {
    if (sec[i].stored != sec[i].raw)
      free(sec[i].stored);
    free(sec[i].raw);
  }
  if (st) {
    free(out);
    return st;
  }
  PROGRESS(1);
#undef PROGRESS
  *data = out;
  *size = total;
  if (report)
    *report = rep;
  return GF_OK;
}

gf_status gf_pack_write(const char *path, const gf_gimage *gimage, const gf_field *field,
                        const gf_pack_options *options, gf_pack_report *report, gf_error *err) {
  void *data;
  size_t size;
  gf_status st = gf_pack_build(gimage, field, options, &data, &size, report, err);
  if (st)
    return st;
  gf_atomic_file *f;
  FILE *fp;
  st = gf_atomic_open(path, &f, &fp, err);
  if (st) {
    free(data);
    return st;
  }
  errno = 0;
  if (fwrite(data, 1, size, fp) != size) {
    int e = errno;
    free(data);
    gf_atomic_abort(f);
    return gf_error_set(err, GF_ERR_IO, "%s: write failed: %s",
                        strcmp(path, "-") == 0 ? "standard output" : path,
                        e ? strerror(e) : "short write");
  }
  free(data);
  return gf_atomic_commit(f, err);
}
